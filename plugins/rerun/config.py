"""Settings of the rerun recorder."""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.config import ConfigError, bounded


@dataclass
class RerunConfig:
    every: int = bounded(5, ge=1, help="record the best individual's episode every K generations (and the last)")
    file: str = bounded("recording.rrd", help="file name inside the run directory")

    def check(self, prefix: str) -> None:
        if not self.file or "/" in self.file:
            raise ConfigError(f"{prefix}.file={self.file}: must be a plain file name (it goes into the run directory)")
