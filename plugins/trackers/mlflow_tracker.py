"""``tracker=mlflow``: one MLflow run per morphdev run, a sweep's jobs in one experiment.

Through ``MlflowClient`` (no global active run, so several morphdev runs in one process keep
apart):

- at the start: the run's config as params (:func:`morphdev.tracker.run_params`), tags naming
  the run directory, the sweep and the job's overrides;
- every generation: each history.csv column as a metric (``fitness/best``, ``body/stage``,
  ...), step = the generation, in one batch;
- at the end: best.json, summary.json, history.csv and the figures (``figures/run.png``, ...)
  as artifacts, and the status FINISHED (KILLED when the run stopped).

The store: ``tracker.uri``, by default ``mlruns/`` in the sweep directory (a SQLite
database, ``mlruns/mlflow.db``, and the artifacts in ``mlruns/artifacts/``), so that every job
of a sweep is in one store and one experiment (named after the sweep directory), or in the
run directory for a single run. (MLflow 3 refuses its older file store unless told to.) ``mlflow-run.json`` in the run
directory names the MLflow run; a resumed run continues it (status RUNNING again) and writes
only the generations and metrics it lacks (:class:`morphdev.tracker.Tracker`).
"""
from __future__ import annotations

import contextlib
import fcntl
import getpass
import tempfile
import time
from pathlib import Path

from morphdev.rundir import read_json, write_json
from morphdev.tracker import Tracker, run_params

from .figures import figures

STATE_FILE = "mlflow-run.json"
STORE, DATABASE = "mlruns", "mlflow.db"
SINGLE_RUN_EXPERIMENT = "morphdev"
# MLflow's limits per log_batch call.
MAX_PARAMS, MAX_METRICS = 100, 1000
ARTIFACTS = ("best.json", "summary.json", "history.csv")
# Hydra's sweep syntax in an override's value: a swept key.
_SWEEP_FUNCTIONS = ("range(", "choice(", "glob(", "interval(")


def sweep_dir(run_dir: Path) -> Path | None:
    """The sweep directory holding ``run_dir`` (Hydra writes its ``multirun.yaml`` there), or None."""
    for parent in list(Path(run_dir).resolve().parents)[:3]:
        if (parent / "multirun.yaml").exists():
            return parent
    return None


def tracking_uri(uri: str, home: Path) -> str:
    """``uri`` as MLflow takes it: as given when it has a scheme; a directory (empty:
    ``<home>/mlruns``) as the SQLite store ``<directory>/mlflow.db``."""
    scheme, sep, _ = uri.partition(":")
    if sep and len(scheme) > 1:
        return uri
    store = Path(uri).expanduser() if uri else Path(home) / STORE
    return f"sqlite:///{store.resolve() / DATABASE}"


def artifact_location(uri: str) -> str | None:
    """Where a new experiment of a SQLite store keeps its artifacts: ``artifacts/`` beside the
    database (MLflow's own default is relative to the working directory); None for the
    other stores, which have their own."""
    if not uri.startswith("sqlite:///"):
        return None
    return (Path(uri.removeprefix("sqlite:///")).parent / "artifacts").as_uri()


def _shown(path: Path) -> str:
    """``path`` relative to the working directory when it is inside it (as Hydra names it)."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(Path(path).resolve())


def _yaml(path: Path):
    import yaml

    try:
        return yaml.safe_load(path.read_text()) if path.exists() else None
    except (OSError, yaml.YAMLError):
        return None


def swept_keys(sweep: Path) -> set[str]:
    """The keys a sweep varies (``seed`` of ``seed=0,1,2``), from its ``multirun.yaml``."""
    config = _yaml(sweep / "multirun.yaml") or {}
    hydra = config.get("hydra") or {}
    keys = set(((hydra.get("sweeper") or {}).get("params") or {}))
    for line in (hydra.get("overrides") or {}).get("task") or []:
        key, _, value = str(line).partition("=")
        if "," in value or value.startswith(_SWEEP_FUNCTIONS):
            keys.add(key.lstrip("+~"))
    return keys


def job_overrides(run_dir: Path) -> list[str]:
    """The job's command-line overrides (``.hydra/overrides.yaml``); none for a run made without Hydra."""
    return [str(o) for o in _yaml(Path(run_dir) / ".hydra" / "overrides.yaml") or []]


def run_name(run_dir: Path, sweep: Path | None, overrides: list[str]) -> str:
    """A sweep's job: ``3: seed=1 morph=hexapod`` (its number and the swept keys' values); a
    single run: its directory."""
    if sweep is None:
        return _shown(run_dir)
    keys = swept_keys(sweep)
    values = [o for o in overrides if o.partition("=")[0].lstrip("+~") in keys]
    job = str(Path(run_dir).resolve().relative_to(sweep))
    return f"{job}: {' '.join(values)}" if values else job


@contextlib.contextmanager
def store_lock(uri: str):
    """For a SQLite store, an exclusive lock on it while the block runs: a sweep's jobs start
    together, and the first to open a new database creates its tables."""
    if not uri.startswith("sqlite:///"):
        yield  # a server or another database takes care of its own
        return
    store = Path(uri.removeprefix("sqlite:///")).parent
    store.mkdir(parents=True, exist_ok=True)
    with open(store / ".morphdev.lock", "a") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


class MlflowTracker(Tracker):
    """One MLflow run, named in ``<run dir>/mlflow-run.json``."""

    def open(self, run) -> dict[str, int]:
        from mlflow.tracking import MlflowClient

        sweep = sweep_dir(self.run_dir)
        self.uri = tracking_uri(self.config.uri, sweep or self.run_dir)
        name = self.config.experiment or (_shown(sweep) if sweep is not None else SINGLE_RUN_EXPERIMENT)
        with store_lock(self.uri):
            self.client = MlflowClient(tracking_uri=self.uri)  # creates a new database's tables
            self.run_id = self._continued()
            experiment = self._experiment(name) if self.run_id is None else None
        params = run_params(run)
        if self.run_id is None:
            overrides = job_overrides(self.run_dir)
            tags = {"mlflow.user": getpass.getuser(), "mlflow.source.name": "python -m morphdev",
                    "morphdev.run_dir": str(self.run_dir.resolve()), "morphdev.overrides": " ".join(overrides),
                    "mlflow.note.content": f"morphdev run {_shown(self.run_dir)}"
                                           + (f": {' '.join(overrides)}" if overrides else "")}
            if sweep is not None:
                tags["morphdev.sweep_dir"] = str(sweep)
            created = self.client.create_run(experiment, run_name=run_name(self.run_dir, sweep, overrides), tags=tags)
            self.run_id = created.info.run_id
            write_json(self.run_dir / STATE_FILE, {"tracking_uri": self.uri, "experiment_id": experiment,
                                                   "run_id": self.run_id})
            logged: dict = {}
        else:
            self.client.update_run(self.run_id, status="RUNNING")
            logged = self.client.get_run(self.run_id).data.params
        self._params({k: v for k, v in params.items() if k not in logged})  # a param once written stays
        return self._held()

    def _continued(self) -> str | None:
        """The MLflow run this run directory was tracked in before, in this store (None: none)."""
        from mlflow.exceptions import MlflowException

        state = self.run_dir / STATE_FILE
        if not state.exists():
            return None
        saved = read_json(state)
        if saved.get("tracking_uri") != self.uri:
            return None  # tracked in another store before: a new run in this one
        try:
            found = self.client.get_run(saved["run_id"])
        except MlflowException:
            return None  # deleted from the store since
        return None if found.info.lifecycle_stage == "deleted" else found.info.run_id

    def _experiment(self, name: str) -> str:
        """The id of experiment ``name``, made if the store has none (restored if deleted)."""
        from mlflow.exceptions import MlflowException

        found = self.client.get_experiment_by_name(name)
        if found is None:
            try:
                return self.client.create_experiment(name, artifact_location=artifact_location(self.uri))
            except MlflowException:  # another job of the sweep made it first (a server's store)
                found = self.client.get_experiment_by_name(name)
        if found.lifecycle_stage == "deleted":
            self.client.restore_experiment(found.experiment_id)
        return found.experiment_id

    def _params(self, params: dict) -> None:
        from mlflow.entities import Param

        items = [Param(k, str(v)) for k, v in params.items()]
        for i in range(0, len(items), MAX_PARAMS):
            self.client.log_batch(self.run_id, params=items[i:i + MAX_PARAMS])

    def _held(self) -> dict[str, int]:
        """Per metric, the last step the MLflow run holds."""
        keys = self.client.get_run(self.run_id).data.metrics
        return {k: max(m.step for m in self.client.get_metric_history(self.run_id, k)) for k in keys}

    def log(self, generation: int, scalars: dict[str, float]) -> None:
        from mlflow.entities import Metric

        now = int(time.time() * 1000)
        metrics = [Metric(k, v, now, generation) for k, v in scalars.items()]
        for i in range(0, len(metrics), MAX_METRICS):
            self.client.log_batch(self.run_id, metrics=metrics[i:i + MAX_METRICS])

    def finish(self, run, summary: dict | None) -> None:
        try:
            for name in ARTIFACTS:
                if (self.run_dir / name).exists():
                    self.client.log_artifact(self.run_id, str(self.run_dir / name))
            with tempfile.TemporaryDirectory(prefix="morphdev-figures-") as tmp:
                for name, png in figures(run.rows, run.quantity.name, self.run_dir).items():
                    path = Path(tmp) / name
                    path.write_bytes(png)
                    self.client.log_artifact(self.run_id, str(path), artifact_path="figures")
        finally:
            self.client.set_terminated(self.run_id, status="FINISHED" if summary is not None else "KILLED")
