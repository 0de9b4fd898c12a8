"""tracker=tensorboard and tracker=mlflow: what they wrote, read back with the trackers' own
readers (tensorboard's EventAccumulator, MLflow's client); a tracked run's history is the
untracked run's; resume after kill -9 and a store ahead of the checkpoint track each
generation once; the MLflow UI serves a sweep's run over HTTP."""
from __future__ import annotations

import csv
import json
import os
import random
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import run_cli

ARGS = ["generations=4", "learner.population=6", "growth.until=2", "record=false"]
ENV = {"MLFLOW_DISABLE_TELEMETRY": "true"}
COLUMNS_OF_NEAT = ("species", "compat_threshold", "species_removed")


def history(run: Path) -> list[dict]:
    with (run / "history.csv").open(newline="") as fh:
        return list(csv.DictReader(fh))


def without_wall(rows: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]


def scalar_name(column: str) -> str:
    """The tracker's name of a history.csv column of a neat quadruped run."""
    from morphdev.tracker import scalar_names

    return scalar_names("leg_length_m", COLUMNS_OF_NEAT, ()).get(column, column)


def tb_scalars(logdir: Path) -> dict[str, list[tuple[int, float]]]:
    """Every scalar in the event files, as TensorBoard reads them: tag -> [(step, value)]."""
    from tensorboard.backend.event_processing import event_accumulator as ea

    acc = ea.EventAccumulator(str(logdir), size_guidance={ea.SCALARS: 0})
    acc.Reload()
    return {tag: [(e.step, e.value) for e in acc.Scalars(tag)] for tag in acc.Tags()[ea.SCALARS]}


def mlflow_client(store: Path):
    from mlflow.tracking import MlflowClient

    return MlflowClient(tracking_uri=f"sqlite:///{store.resolve() / 'mlflow.db'}")


def mlflow_metrics(client, run_id: str) -> dict[str, list[tuple[int, float]]]:
    keys = client.get_run(run_id).data.metrics
    return {k: sorted((m.step, m.value) for m in client.get_metric_history(run_id, k)) for k in keys}


def assert_holds_history_once(series: dict, rows: list[dict], as_stored=float) -> None:
    """Each history column is a series with one value per generation, the history's (the
    wall time, a timing, only once per generation)."""
    columns = [c for c in rows[0] if c not in ("generation", "wall_s")]
    for column in columns:
        points = series[scalar_name(column)]
        assert [s for s, _ in points] == list(range(len(rows))), column  # every generation once
        assert [v for _, v in points] == [as_stored(float(r[column])) for r in rows], column
    assert [s for s, _ in series["run/wall_s"]] == list(range(len(rows)))


def float32(x: float) -> float:
    """TensorBoard keeps a scalar as a 32-bit float."""
    return float(np.float32(x))


@pytest.fixture(scope="module", autouse=True)
def no_telemetry():
    os.environ.update(ENV)  # in-process runs too; pytest's own variable turns it off as well
    yield


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    """The untracked run the tracked ones must equal."""
    run = tmp_path_factory.mktemp("plain") / "run"
    out = run_cli(*ARGS, "seed=3", f"hydra.run.dir={run}", cwd=run.parent, env=ENV)
    assert out.returncode == 0, out.stderr
    return run


@pytest.fixture(scope="module")
def tb_run(tmp_path_factory):
    run = tmp_path_factory.mktemp("tb") / "run"
    out = run_cli(*ARGS, "seed=3", "tracker=tensorboard", f"hydra.run.dir={run}", cwd=run.parent, env=ENV)
    assert out.returncode == 0, out.stderr
    return run


@pytest.fixture(scope="module")
def ml_sweep(tmp_path_factory):
    """A sweep of two jobs (seed=3,4) tracked in MLflow, in the sweep directory's store; the
    jobs run side by side, so both open the new store at once."""
    sweep = tmp_path_factory.mktemp("ml") / "sweep"
    out = run_cli("-m", *ARGS, "seed=3,4", "tracker=mlflow", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2",
                  f"hydra.sweep.dir={sweep}", cwd=sweep.parent, env=ENV)
    assert out.returncode == 0, out.stderr[-3000:]
    # the store beside the jobs is no job of the sweep
    assert out.stdout.splitlines()[-1].startswith(f"morphdev: sweep done: 2 of 2 runs finished in {sweep}")
    return sweep


@pytest.mark.slow
def test_tensorboard_holds_the_history_the_config_and_the_figures(tb_run):
    from tensorboard.backend.event_processing import event_accumulator as ea
    from tensorboard.plugins.hparams import plugin_data_pb2

    rows = history(tb_run)
    logdir = tb_run / "tensorboard"
    assert_holds_history_once(tb_scalars(logdir), rows, as_stored=float32)
    acc = ea.EventAccumulator(str(logdir), size_guidance={ea.IMAGES: 0})
    acc.Reload()
    hparams = acc.PluginTagToContent("hparams")
    start = plugin_data_pb2.HParamsPluginData.FromString(hparams["_hparams_/session_start_info"]).session_start_info
    assert start.hparams["seed"].number_value == 3 and start.hparams["learner.population"].number_value == 6
    assert start.hparams["morph"].string_value == "quadruped" and start.hparams["morph.name"].string_value == "legged"
    assert start.hparams["growth.until"].number_value == 2
    experiment = plugin_data_pb2.HParamsPluginData.FromString(hparams["_hparams_/experiment"]).experiment
    assert [m.name.tag for m in experiment.metric_infos] == ["fitness/best_ever", "fitness/best", "fitness/median"]
    end = plugin_data_pb2.HParamsPluginData.FromString(hparams["_hparams_/session_end_info"]).session_end_info
    assert end.status == 1  # STATUS_SUCCESS: the run finished
    (image,) = acc.Images("figures/run")
    assert image.step == len(rows) - 1 and image.encoded_image_string.startswith(b"\x89PNG")
    assert (image.width, image.height) == (700, 520)


@pytest.mark.slow
def test_tracked_runs_have_the_untracked_runs_history(plain, tb_run, ml_sweep):
    """Trackers change nothing a run computes: its random generators are kept around them."""
    for tracked in (tb_run, ml_sweep / "0"):  # job 0 of the sweep is seed=3
        assert without_wall(history(tracked)) == without_wall(history(plain))
        assert (tracked / "best.json").read_text() == (plain / "best.json").read_text()
    assert not (plain / "tensorboard").exists() and not (plain / "mlflow-run.json").exists()


@pytest.mark.slow
def test_mlflow_has_the_sweep_as_one_experiment_with_a_run_per_job(ml_sweep, tmp_path):
    client = mlflow_client(ml_sweep / "mlruns")
    experiment = client.get_experiment_by_name("sweep")  # the sweep directory, relative to where it ran
    assert experiment is not None, [e.name for e in client.search_experiments()]
    runs = {r.info.run_name: r for r in client.search_runs([experiment.experiment_id])}
    assert sorted(runs) == ["0: seed=3", "1: seed=4"]
    for job, name in (("0", "0: seed=3"), ("1", "1: seed=4")):
        run = runs[name]
        assert json.loads((ml_sweep / job / "mlflow-run.json").read_text())["run_id"] == run.info.run_id
        assert run.info.status == "FINISHED"
        assert run.data.params["seed"] == job.replace("0", "3").replace("1", "4")
        assert run.data.params["learner.population"] == "6" and run.data.params["morph"] == "quadruped"
        assert run.data.params["growth.until"] == "2" and run.data.params["tracker.name"] == "mlflow"
        assert run.data.tags["morphdev.run_dir"] == str((ml_sweep / job).resolve())
        assert run.data.tags["morphdev.sweep_dir"] == str(ml_sweep.resolve())
        assert_holds_history_once(mlflow_metrics(client, run.info.run_id), history(ml_sweep / job))
        artifacts = {a.path for a in client.list_artifacts(run.info.run_id)}
        assert {"best.json", "summary.json", "history.csv", "figures"} <= artifacts
        assert [a.path for a in client.list_artifacts(run.info.run_id, "figures")] == ["figures/run.png"]
        got = Path(client.download_artifacts(run.info.run_id, "best.json", str(tmp_path / job)))
        assert got.read_text() == (ml_sweep / job / "best.json").read_text()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _get(url: str) -> tuple[int, bytes]:
    with urllib.request.urlopen(url, timeout=10) as reply:
        return reply.status, reply.read()


@pytest.mark.slow
def test_the_mlflow_ui_serves_the_sweeps_run(ml_sweep):
    """``mlflow ui`` on the sweep's store, on localhost: its page, the run and its best.json over HTTP."""
    port = _free_port()
    run_id = json.loads((ml_sweep / "1" / "mlflow-run.json").read_text())["run_id"]
    env = {**os.environ, **ENV, "MLFLOW_SERVER_ENABLE_JOB_EXECUTION": "false"}  # no job workers
    server = subprocess.Popen(
        [sys.executable, "-m", "mlflow", "ui", "--backend-store-uri", f"sqlite:///{ml_sweep / 'mlruns' / 'mlflow.db'}",
         "--host", "127.0.0.1", "--port", str(port), "--workers", "1"],
        # its artifacts (uploaded over HTTP below) go to ./mlartifacts of where it runs: the test's folder
        cwd=ml_sweep.parent, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 180
        while True:
            try:
                if _get(f"{base}/health")[0] == 200:
                    break
            except OSError:
                pass
            assert server.poll() is None, server.stderr.read().decode()[-2000:]
            assert time.monotonic() < deadline, "mlflow ui did not answer in 180 s"
            time.sleep(1)
        status, page = _get(f"{base}/")
        assert status == 200 and b"<title>MLflow</title>" in page
        status, body = _get(f"{base}/ajax-api/2.0/mlflow/runs/get?run_id={run_id}")
        run = json.loads(body)["run"]
        assert run["info"]["run_name"] == "1: seed=4" and run["info"]["status"] == "FINISHED"
        metrics = {m["key"]: m["value"] for m in run["data"]["metrics"]}
        assert metrics["fitness/best"] == float(history(ml_sweep / "1")[-1]["best"])
        status, best = _get(f"{base}/get-artifact?path=best.json&run_uuid={run_id}")
        assert json.loads(best) == json.loads((ml_sweep / "1" / "best.json").read_text())
        # a run tracked through the server (tracker.uri=http://...), its artifacts uploaded to it
        served = ml_sweep.parent / "served"
        out = run_cli(*ARGS, "seed=3", "tracker=mlflow", f"tracker.uri={base}", "tracker.experiment=over http",
                      f"hydra.run.dir={served}", cwd=ml_sweep.parent, env=ENV)
        assert out.returncode == 0, out.stderr[-3000:]
        from mlflow.tracking import MlflowClient

        client = MlflowClient(tracking_uri=base)
        (run,) = client.search_runs([client.get_experiment_by_name("over http").experiment_id])
        assert run.info.status == "FINISHED"
        assert run.info.run_name == "served"  # its directory, relative to where it ran
        assert_holds_history_once(mlflow_metrics(client, run.info.run_id), history(served))
        assert {a.path for a in client.list_artifacts(run.info.run_id)} >= {"best.json", "figures"}
    finally:
        os.killpg(server.pid, signal.SIGTERM)  # the server and its uvicorn worker: this test's own group
        try:
            server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(server.pid, signal.SIGKILL)
            server.wait(timeout=30)


def _run(overrides: list[str], run_dir: Path) -> None:
    """A run in this process, as the command line composes it."""
    from morphdev.experiment import plan, run_experiment
    from morphdev.replay import compose_config
    from omegaconf import OmegaConf

    cfg = compose_config([*ARGS, "seed=5", "progress=false", "hydra.mode=RUN", *overrides])
    run_experiment(plan(cfg), run_dir, OmegaConf.to_container(cfg, resolve=True))


@pytest.mark.slow
@pytest.mark.parametrize("tracker", ["tensorboard", "mlflow"])
def test_a_store_ahead_of_the_checkpoint_gets_no_generation_twice(tmp_path, tracker):
    """What a run killed after its tracker wrote a generation and before that generation's
    checkpoint leaves: the store holds generations the resumed run repeats. Made exactly so:
    a tracked run (ahead) and a run of the same config saved only up to generation 1,
    untracked, given the tracked run's store, then resumed with the tracker (the tracker is
    not part of the config's fingerprint, so it may be added on a resume)."""
    store = tmp_path / "store"
    chosen = [f"tracker={tracker}"] + ([f"tracker.uri={store}"] if tracker == "mlflow" else [])
    ahead, behind = tmp_path / "ahead", tmp_path / "behind"
    _run(chosen, ahead)
    _run(["generations=2"], behind)
    if tracker == "tensorboard":
        shutil.copytree(ahead / "tensorboard", behind / "tensorboard")
    else:
        shutil.copy(ahead / "mlflow-run.json", behind / "mlflow-run.json")
    _run([*chosen, "generations=4"], behind)
    rows = history(behind)
    assert without_wall(rows) == without_wall(history(ahead))
    if tracker == "tensorboard":
        assert_holds_history_once(tb_scalars(behind / "tensorboard"), rows, as_stored=float32)
        assert len(list((behind / "tensorboard").glob("events.out.tfevents.*"))) == 2  # one file per session
    else:
        client = mlflow_client(store)
        (only,) = client.search_runs([e.experiment_id for e in client.search_experiments()])
        assert only.info.run_id == json.loads((behind / "mlflow-run.json").read_text())["run_id"]
        assert only.info.status == "FINISHED"
        series = mlflow_metrics(client, only.info.run_id)
        # the values the store held first: the first run's wall times, the rest identical
        assert [v for _, v in series["run/wall_s"]] == [float(r["wall_s"]) for r in history(ahead)]
        assert_holds_history_once(series, [{**r, "wall_s": a["wall_s"]} for r, a in zip(rows, history(ahead))])


def _start(args: list[str], cwd: Path) -> subprocess.Popen:
    env = {**os.environ, **ENV}
    env.pop("HYDRA_FULL_ERROR", None)
    return subprocess.Popen([sys.executable, "-m", "morphdev", *args], cwd=cwd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _wait_for_generation(proc: subprocess.Popen, k: int) -> None:
    for line in proc.stdout:  # "gen 3/20 ..." follows generation 2
        words = line.split()
        if words[:1] == ["gen"] and words[1].startswith(f"{k + 1}/"):
            return
    raise AssertionError(f"run ended before generation {k}: {proc.stderr.read()[-2000:]}")


@pytest.mark.slow
@pytest.mark.parametrize("tracker", ["tensorboard", "mlflow"])
def test_kill_9_then_resume_tracks_every_generation_once(tmp_path, tracker):
    gens = 20
    run = tmp_path / "run"
    args = [f"generations={gens}", "learner.population=6", "growth.until=5", "record=false", "seed=7",
            f"tracker={tracker}", f"hydra.run.dir={run}"]
    proc = _start(args, tmp_path)
    _wait_for_generation(proc, random.Random(f"{tracker}-kill").randint(2, 6))
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert not (run / "summary.json").exists()
    first = json.loads((run / "mlflow-run.json").read_text())["run_id"] if tracker == "mlflow" else None
    out = run_cli(*args, cwd=tmp_path, env=ENV)
    assert out.returncode == 0, out.stderr[-3000:]
    assert "resuming" in out.stdout
    rows = history(run)
    assert len(rows) == gens
    if tracker == "tensorboard":
        assert_holds_history_once(tb_scalars(run / "tensorboard"), rows, as_stored=float32)
    else:
        client = mlflow_client(run / "mlruns")
        (only,) = client.search_runs([e.experiment_id for e in client.search_experiments()])
        assert only.info.run_id == first and only.info.status == "FINISHED"  # the same MLflow run, continued
        # wall_s of a generation the killed session tracked stays that session's
        assert_holds_history_once(mlflow_metrics(client, only.info.run_id), rows)


@pytest.mark.slow
@pytest.mark.parametrize("args,line", [
    (["tracker=mlflow", "tracker.uri=ftp://host/store"],
     "tracker.uri=ftp://host/store: unknown tracking URI scheme 'ftp'; use one of file:, sqlite:, http:, https:, "
     "postgresql:, mysql:, mssql:, databricks: or a directory"),
    (["tracker=tensorboard", "tracker.dir=../elsewhere"],
     "tracker.dir=../elsewhere: must be a folder inside the run directory (a relative path without ..)"),
    (["tracker=wandb"], "tracker=wandb: unknown option; known: mlflow, none, tensorboard"),
    (["tracker=mlflow", "tracker.experimnet=x"],
     "tracker.experimnet=x: tracker=mlflow has no key 'experimnet'; did you mean tracker.experiment?"),
])
def test_bad_tracker_settings_are_refused_in_one_line(tmp_path, args, line):
    out = run_cli(*args, "--cfg", "job", cwd=tmp_path, env=ENV)
    assert out.returncode == 2
    assert out.stderr.strip() == f"morphdev: error: {line}"


@pytest.mark.slow
def test_a_store_that_cannot_be_opened_stops_the_run_in_one_line(tmp_path):
    out = run_cli(*ARGS, "tracker=mlflow", "tracker.uri=sqlite:////proc/morphdev/mlflow.db",
                  f"hydra.run.dir={tmp_path / 'run'}", cwd=tmp_path, env=ENV)
    assert out.returncode == 2
    assert out.stderr.strip() == (
        "morphdev: error: tracker=mlflow: cannot open its store: FileNotFoundError: [Errno 2] No such file or "
        "directory: '/proc/morphdev'")
    assert not (tmp_path / "run" / "checkpoint.json").exists()


@pytest.mark.slow
def test_tracker_none_adds_nothing_and_the_tracker_is_not_in_the_fingerprint():
    from omegaconf import OmegaConf

    from morphdev.checkpoint import fingerprint
    from morphdev.replay import compose_config

    def task(overrides):
        cfg = compose_config(overrides)
        return {k: OmegaConf.to_container(v, resolve=True) if OmegaConf.is_config(v) else v
                for k, v in cfg.items() if k != "hydra"}

    default = task([])
    assert "tracker" not in default and task(["tracker=none"]) == default
    tracked = task(["tracker=mlflow"])
    assert tracked["tracker"] == {"name": "mlflow", "uri": "", "experiment": ""}
    assert fingerprint(tracked) == fingerprint(default)


def test_scalar_names_group_history_columns():
    from morphdev.tracker import scalar_names

    names = scalar_names("body_length_m", ["sigma"], ["dev_start_leg_length_m_median"])
    assert names["best"] == "fitness/best" and names["q75"] == "fitness/q75"
    assert names["stage"] == "body/stage" and names["body_length_m"] == "body/body_length_m"
    assert names["evaluations"] == "run/evaluations" and names["sigma"] == "learner/sigma"
    assert names["dev_start_leg_length_m_median"] == "development/dev_start_leg_length_m_median"


def test_a_tracker_call_leaves_the_random_generators_as_they_were():
    from morphdev.tracker import keeping_generators

    random.seed(1)
    np.random.seed(1)
    with keeping_generators():
        random.random(), np.random.random(5)  # a library drawing from the global generators
    assert (random.random(), np.random.random()) == (random.Random(1).random(), np.random.RandomState(1).random())
