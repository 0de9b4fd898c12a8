"""learner=mapelites (pyribs) and the behaviour descriptors, on the real engines.

The contacts a duty-factor descriptor reads change no episode, bit for bit; a run keeps an
archive whose numbers agree with its history.csv on every engine, every emitter and both
archive kinds; resume after kill -9 gives the files of a straight run, the archive
included; replay of a cell gives the elite's stored objective; the heatmaps are drawn.
"""
from __future__ import annotations

import csv
import math
import signal

import numpy as np
import pytest

from morphdev.config import ConfigError
from morphdev.evaluator import SimulatorSpec
from tests.conftest import run_cli, run_history
from tests.reliability.test_resume import history, start, wait_for_generation

SMALL = ["generations=3", "learner.population=8", "growth.until=2", "learner.snapshot_every=1"]


def quadruped(stage: float = 0.5):
    from morphdev.plugins import get_registry

    return get_registry().build("morphology", "legged", {}, "morph").body(stage)


def random_targets(body, episodes: int = 3, seed: int = 0) -> np.ndarray:
    lo, hi = body.control_ranges()
    return lo + np.random.default_rng(seed).random((episodes, 30, body.n_controls)) * (hi - lo)


def archive(run) -> dict:
    with np.load(run / "archive.npz", allow_pickle=False) as npz:
        return {k: npz[k] for k in npz.files}


def rows(run) -> list[dict]:
    with open(run / "history.csv", newline="") as fh:
        return list(csv.DictReader(fh))


# -- contacts --------------------------------------------------------------------------------

ENGINES = [("mujoco", {"batch_path": "rollout"}), ("mujoco", {"batch_path": "batch"}),
           ("mujoco", {"batch_path": "python"}), ("pybullet", {}), ("dart", {})]


@pytest.mark.slow
@pytest.mark.parametrize("engine,config", ENGINES, ids=[f"{e}-{c.get('batch_path', '')}" for e, c in ENGINES])
def test_contacts_change_no_episode_and_find_the_feet(engine, config):
    body = quadruped()
    targets = random_targets(body)
    plain = SimulatorSpec(engine, config, {}).build()
    touching = SimulatorSpec(engine, config, {}, contacts=True).build()
    try:
        a, b = plain.simulate_batch(body, targets), touching.simulate_batch(body, targets)
        assert a.contacts is None
        assert np.array_equal(a.front_end, b.front_end) and np.array_equal(a.unstable, b.unstable)
        assert b.contacts.shape == (3, 600, len(body.links)) and b.contacts.dtype == bool
        # standing still (every target 0), the four tibias stand and nothing else touches
        still = touching.simulate_batch(body, np.zeros((1, 30, body.n_controls))).contacts[0].mean(axis=0)
        feet = [i for i, link in enumerate(body.links) if link.name.endswith("tibia")]
        assert np.all(still[feet] > 0.95), still
        assert np.all(np.delete(still, feet) == 0.0), still
        one = touching.simulate_policy(body, lambda k, obs: targets[0, k])
        assert np.array_equal(one.front_end, b.front_end[:1]) and np.array_equal(one.contacts, b.contacts[:1])
    finally:
        plain.close()
        touching.close()


def test_a_simulator_without_contacts_refuses_to_report_them():
    from morphdev.simulator import Simulator

    class Mute(Simulator):
        def simulate_batch(self, body, targets, threads=1, growth=None):
            raise NotImplementedError

        def trajectory(self, body, targets, growth=None):
            raise NotImplementedError

    with pytest.raises(NotImplementedError, match="does not report contacts"):
        Mute(None, None).report_contacts()


# -- descriptors -----------------------------------------------------------------------------

def descriptor(name: str, **settings):
    from morphdev.plugins import get_registry

    return get_registry().build("descriptor", name, settings, "learner.descriptor")


@pytest.mark.slow
def test_duty_factor_is_each_foots_fraction_of_steps_on_the_ground():
    from morphdev.episode import EpisodeConfig

    body = quadruped()
    sim = SimulatorSpec("mujoco", {}, {}, contacts=True).build()
    try:
        result = sim.simulate_batch(body, random_targets(body, 4, seed=2))
    finally:
        sim.close()
    duty = descriptor("duty_factor")
    assert duty.needs_contacts
    assert duty.names(body) == [f"duty_leg{i}{s}_tibia" for i in (0, 1) for s in "lr"]
    assert duty.ranges(body) == [(0.0, 1.0)] * 4
    feet = [body.links.index(body.link(n.removeprefix("duty_"))) for n in duty.names(body)]
    got = duty.describe(body, result, EpisodeConfig())
    assert np.array_equal(got, result.contacts[:, :, feet].sum(axis=1) / 600)
    assert len({tuple(r) for r in got}) == 4 and np.all((got > 0) & (got < 1))  # gaits differ, feet lift
    named = descriptor("duty_factor", feet=["leg1r_tibia", "leg0l_tibia"])
    assert np.array_equal(named.describe(body, result, EpisodeConfig()), got[:, [3, 0]])
    with pytest.raises(ConfigError, match=r"learner.descriptor.feet=\['paw'\]: paw not a link"):
        descriptor("duty_factor", feet=["paw"]).names(body)


def test_displacement_is_the_direction_and_length_moved():
    from morphdev.episode import EpisodeConfig
    from morphdev.simulator import BatchResult

    body = quadruped()
    start = np.array([[0.1, 0.0, 0.05], [0.1, 0.0, 0.05], [0.0, 0.2, 0.05]])
    end = np.array([[0.4, 0.0, 0.05], [0.1, -0.5, 0.07], [-0.3, 0.5, 0.05]])
    got = descriptor("displacement").describe(body, BatchResult(start, end, np.zeros(3, bool)), EpisodeConfig())
    assert got == pytest.approx(np.array([[0.0, 0.3], [-math.pi / 2, 0.5], [3 * math.pi / 4, math.hypot(0.3, 0.3)]]))
    assert descriptor("displacement", max_length=2.5).ranges(body) == [(-math.pi, math.pi), (0.0, 2.5)]


# -- runs ------------------------------------------------------------------------------------

def check_run(run, population: int = 8, generations: int = 3, offset: float = -1.0) -> dict:
    """The archive agrees with history.csv: QD score, coverage, elites, best objective."""
    table = rows(run)
    assert len(table) == generations
    data = archive(run)
    last = table[-1]
    cells = int(np.prod(data["bins"])) if "bins" in data else len(data["centroids"])
    assert int(last["elites"]) == len(data["cell"]) > 0
    assert float(last["coverage"]) == pytest.approx(len(data["cell"]) / cells)
    assert float(last["qd_score"]) == pytest.approx(np.sum(data["objective"] - offset))
    assert float(last["archive_best"]) == pytest.approx(data["objective"].max())
    assert data["objective"].max() <= float(last["best_ever"]) + 1e-12
    assert np.all(data["objective"] > offset)
    assert np.all((data["descriptors"] >= data["lower"]) & (data["descriptors"] <= data["upper"]))
    assert data["params"].shape[0] == len(data["cell"]) and len(np.unique(data["cell"])) == len(data["cell"])
    qd = [float(r["qd_score"]) for r in table]
    if "cma_mae" not in str(run):  # MAP-Elites only ever improves a cell or fills a new one
        assert qd == sorted(qd) and [int(r["elites"]) for r in table] == sorted(int(r["elites"]) for r in table)
    assert sorted(p.name for p in (run / "archives").iterdir()) == [f"gen_{g:05d}.npz" for g in range(generations)]
    return data


@pytest.mark.slow
@pytest.mark.parametrize("engine", ["mujoco", "pybullet", "dart"])
def test_a_run_on_every_engine(tmp_path, engine):
    run_history([f"sim={engine}", "learner=mapelites", *SMALL], tmp_path)
    data = check_run(tmp_path)
    assert list(data["names"]) == [f"duty_leg{i}{s}_tibia" for i in (0, 1) for s in "lr"]


VARIANTS = {"iso_line": ["learner.emitter=iso_line"],
            "cma_me": ["learner.emitter=cma_me", "learner.emitters=2"],
            "cma_mae-cvt": ["learner.emitter=cma_mae", "learner.archive=cvt", "learner.cvt_cells=30",
                            "learner.cvt_samples=3000"],
            "closed_loop-displacement": ["learner.closed_loop=true", "learner/descriptor=displacement",
                                         "learner.bins=[8,4]", "learner.population=4"]}


@pytest.mark.slow
@pytest.mark.parametrize("variant", list(VARIANTS))
def test_emitters_archives_and_closed_loop(tmp_path, variant):
    run = tmp_path / variant
    run_history(["learner=mapelites", *SMALL, *VARIANTS[variant]], run)
    data = check_run(run)
    if variant.startswith("cma_mae"):
        assert data["centroids"].shape == (30, 4) and "bins" not in data
    if variant.startswith("closed_loop"):
        assert list(data["names"]) == ["direction", "length"] and list(data["bins"]) == [8, 4]


@pytest.mark.slow
def test_the_pool_evaluator_gives_the_serial_run(tmp_path):
    serial = run_history(["learner=mapelites", *SMALL, "evaluator=serial"], tmp_path / "serial")
    pool = run_history(["learner=mapelites", *SMALL, "evaluator=pool", "evaluator.workers=2"], tmp_path / "pool")
    assert pool == serial
    a, b = archive(tmp_path / "serial"), archive(tmp_path / "pool")
    assert all(np.array_equal(a[k], b[k]) for k in a)


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["gaussian", "cma_mae-cvt"])
def test_kill_9_then_resume_equals_a_straight_run(tmp_path, variant):
    args = ["learner=mapelites", "generations=12", "learner.population=6", "growth.until=5", "seed=5",
            "learner.snapshot_every=4", "record=false", *({"gaussian": [], "cma_mae-cvt": VARIANTS["cma_mae-cvt"]}[variant])]
    straight = tmp_path / "straight"
    assert run_cli(*args, f"hydra.run.dir={straight}", cwd=tmp_path).returncode == 0
    crashed = tmp_path / "crashed"
    proc = start([*args, f"hydra.run.dir={crashed}"], tmp_path)
    wait_for_generation(proc, 5)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert not (crashed / "summary.json").exists()
    out = run_cli(*args, f"hydra.run.dir={crashed}", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "resuming" in out.stdout
    assert history(crashed) == history(straight)
    assert "qd_score" in history(crashed)[0]
    a, b = archive(crashed), archive(straight)
    assert sorted(a) == sorted(b) and all(np.array_equal(a[k], b[k]) for k in a)
    assert sorted(p.name for p in (crashed / "archives").iterdir()) == ["gen_00000.npz", "gen_00004.npz",
                                                                         "gen_00008.npz", "gen_00011.npz"]


@pytest.mark.slow
def test_replay_a_cell_and_draw_the_heatmaps(tmp_path):
    run = tmp_path / "run"
    out = run_cli("learner=mapelites", *SMALL, "record=false", f"hydra.run.dir={run}", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    data = archive(run)
    for i in (0, len(data["cell"]) - 1):
        grid = ",".join(str(int(g)) for g in np.unravel_index(data["cell"][i], data["bins"]))
        r = run_cli(str(run), "--cell", grid, "--no-record", cwd=tmp_path, module="morphdev.replay")
        assert r.returncode == 0, r.stderr
        assert f"cell {data['cell'][i]} (duty_leg0l_tibia" in r.stdout
        assert f"fitness {data['objective'][i]:+.6f} (equal to the stored" in r.stdout
    r = run_cli(str(run), "--cell", "best", "--no-record", cwd=tmp_path, module="morphdev.replay")
    assert f"fitness {data['objective'].max():+.6f} (equal to" in r.stdout
    empty = next(c for c in range(625) if c not in set(data["cell"].tolist()))
    r = run_cli(str(run), "--cell", str(empty), cwd=tmp_path, module="morphdev.replay")
    assert r.returncode == 2 and f"cell {empty} holds no elite" in r.stderr and len(r.stderr.splitlines()) == 1
    r = run_cli(str(run), "--axes", "1,2", cwd=tmp_path, module="morphdev_plugins.mapelites.heatmap")
    assert r.returncode == 0, r.stderr
    drawn = {line.rsplit("/", 1)[1] for line in r.stdout.split()}
    assert drawn == {"heatmap.png", "heatmaps.png", "parallel.png", "qd.png"}
    assert all((run / name).stat().st_size > 10_000 for name in drawn)


@pytest.mark.slow
def test_rescore_places_every_elite_again_on_the_grown_body(tmp_path):
    """Without growth the rescored archive is the stored one, bit for bit; with growth the elites
    scored on shorter legs are counted, and the numbers land in rescored.json and one CSV."""
    import json

    fixed, grown = tmp_path / "fixed", tmp_path / "grown"
    for run, until in ((fixed, 0), (grown, 2)):
        out = run_cli("learner=mapelites", *SMALL, f"growth.until={until}", "record=false", f"hydra.run.dir={run}",
                      cwd=tmp_path)
        assert out.returncode == 0, out.stderr
    r = run_cli(str(tmp_path), "--out", str(tmp_path / "rescored.csv"), cwd=tmp_path,
                module="morphdev_plugins.mapelites.rescore")
    assert r.returncode == 0, r.stderr
    same = json.loads((fixed / "rescored.json").read_text())
    assert same["objective_changed"] == same["moved_cell"] == same["scored_elsewhere"] == 0  # bit for bit
    assert same["qd_score_after"] == pytest.approx(same["qd_score_before"], rel=1e-12)  # summed in another order
    assert same["best_after"] == same["best_before"] and same["elites_after"] == same["elites_before"]
    data, moved = archive(grown), json.loads((grown / "rescored.json").read_text())
    assert moved["scored_elsewhere"] == pytest.approx(np.mean(data["stage"] != 1.0)) and moved["scored_elsewhere"] > 0
    assert 0 < moved["elites_after"] <= moved["elites_before"] == len(data["cell"])
    assert moved["coverage_after"] == pytest.approx(moved["elites_after"] / 625)
    with open(tmp_path / "rescored.csv", newline="") as fh:
        assert sorted(row["run"] for row in csv.DictReader(fh)) == [str(fixed), str(grown)]
    with open(tmp_path / "rescored_compared.csv", newline="") as fh:
        compared = {row["value"]: row for row in csv.DictReader(fh)}
    assert compared["qd_score_after"]["growth.until"] == "2" and compared["qd_score_after"]["against"] == "0"
    assert float(compared["qd_score_after"]["median"]) == pytest.approx(moved["qd_score_after"])
    assert float(compared["qd_score_after"]["median_against"]) == pytest.approx(same["qd_score_after"])
    r = run_cli(str(tmp_path / "nothing"), cwd=tmp_path, module="morphdev_plugins.mapelites.rescore")
    assert r.returncode == 2 and "no MAP-Elites run" in r.stderr and len(r.stderr.splitlines()) == 1


def test_bad_settings_are_one_line(tmp_path):
    from morphdev.experiment import plan
    from morphdev.replay import compose_config

    def refused(*overrides):
        with pytest.raises(ConfigError) as err:
            plan(compose_config(["learner=mapelites", *overrides]))
        return str(err.value)

    assert "learner.emitters=3: must divide learner.population=50" in refused("learner.emitters=3")
    assert "sim=ode does not report" in refused("sim=ode")
    assert "learner/descriptor=displacement" in refused("sim=ode")
    plan(compose_config(["learner=mapelites", "sim=ode", "learner/descriptor=displacement"]))  # no contacts: fine


@pytest.mark.slow
def test_bins_per_descriptor_must_match(tmp_path):
    r = run_cli("learner=mapelites", "learner.bins=[3,3]", "generations=1", "learner.population=4", "record=false",
                f"hydra.run.dir={tmp_path / 'r'}", cwd=tmp_path)
    assert r.returncode != 0 and "learner.bins=[3, 3]: one number, or one per descriptor" in r.stderr
