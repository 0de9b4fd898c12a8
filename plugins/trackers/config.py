"""Settings of the trackers (``tracker=tensorboard``, ``tracker=mlflow``)."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import PurePosixPath

from morphdev.config import ConfigError, bounded

# Tracking URIs by scheme, as MLflow reads them; a URI without one is a local directory.
MLFLOW_SCHEMES = ("file", "sqlite", "http", "https", "postgresql", "mysql", "mssql", "databricks")


@dataclass
class TensorBoardConfig:
    """The run's scalars, config and figures as TensorBoard event files in the run directory."""

    dir: str = bounded("tensorboard", help="folder of the event files, inside the run directory")

    def check(self, prefix: str) -> None:
        path = PurePosixPath(self.dir)
        if not self.dir or path.is_absolute() or ".." in path.parts or "\\" in self.dir:
            raise ConfigError(f"{prefix}.dir={self.dir}: must be a folder inside the run directory "
                              "(a relative path without ..)")


@dataclass
class MlflowConfig:
    """One MLflow run per morphdev run: params, metrics per generation, best.json and figures."""

    uri: str = bounded("", help="tracking URI (sqlite:///<file>, http(s)://<server>, ...) or a directory (a "
                                "SQLite store in it); empty: the store mlruns/ in the sweep directory (a single "
                                "run: in its run directory)")
    experiment: str = bounded("", help="experiment name; empty: the sweep directory's path (a single run: "
                                       "morphdev)")

    def check(self, prefix: str) -> None:
        scheme, sep, _ = self.uri.partition(":")
        if sep and len(scheme) > 1 and scheme.lower() not in MLFLOW_SCHEMES:  # "C:" is a drive
            raise ConfigError(f"{prefix}.uri={self.uri}: unknown tracking URI scheme {scheme!r}; use one of "
                              f"{', '.join(s + ':' for s in MLFLOW_SCHEMES)} or a directory")
