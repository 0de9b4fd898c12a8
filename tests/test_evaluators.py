"""Evaluators against the real engines: every evaluator gives serial's fitness on a seeded
population (bitwise for MuJoCo and pybullet, DART within its declared tolerance), the
closed-loop fallback, `auto`'s choice, and the pool's and Ray's behaviour when a worker is
killed mid-generation (retry once, then a clear error; never a hang)."""
from __future__ import annotations

import dataclasses
import os
import signal
import sys
import threading
import time
from pathlib import Path

import numpy as np
import psutil
import pytest

from morphdev.episode import EpisodeConfig
from morphdev.evaluator import SimulatorSpec
from morphdev.learner import Candidates
from morphdev.plugins import get_registry
from morphdev_plugins.evaluators.slices import WorkerFailed, contiguous_slices, dispatch_chunks
from tests.conftest import shipped_option

SHORT = EpisodeConfig(control_steps=10)  # 200 physics steps: the same code paths, faster


class RandomCandidates(Candidates):
    """Seeded open-loop controllers: outputs a smooth random function of the inputs."""

    def __init__(self, n: int, n_outputs: int, seed: int, open_loop: bool = True):
        rng = np.random.default_rng(seed)
        self.w = rng.normal(0.0, 2.0, (n, n_outputs, 2))
        self.open_loop = open_loop

    @property
    def size(self) -> int:
        return len(self.w)

    def outputs(self, inputs: np.ndarray) -> np.ndarray:
        return 1.0 / (1.0 + np.exp(-np.einsum("pai,ki->pka", self.w, inputs)))

    def policy(self, index: int):
        w = self.w[index]
        # Closed loop: the joint positions (inputs after the first two) feed back.
        return lambda x: 1.0 / (1.0 + np.exp(-(w @ x[:2] - 0.5 * np.tanh(x[2:]).sum())))


def spec(name: str, episode: EpisodeConfig = SHORT) -> SimulatorSpec:
    return SimulatorSpec(name, {}, dataclasses.asdict(episode))


def body(legs: int = 4, stage: float = 0.5):
    return get_registry().build("morphology", "legged", {"legs": legs}).body(stage)


def evaluator(name: str, sim: str, episode: EpisodeConfig = SHORT, **config):
    return get_registry().build("evaluator", name, config, prefix="evaluator", spec=spec(sim, episode))


def workers_alive(ev) -> list[int]:
    return [pid for pid in ev.worker_pids() if pid is not None and psutil.pid_exists(pid)
            and psutil.Process(pid).status() != psutil.STATUS_ZOMBIE]


def assert_gone(pids) -> None:
    """None of ``pids`` is still a process, not even a zombie (all were reaped)."""
    alive = [pid for pid in pids if pid is not None and psutil.pid_exists(pid)]
    assert alive == [], f"left behind: {[psutil.Process(p) for p in alive]}"


@pytest.fixture(scope="module")
def mujoco_pool():
    pytest.importorskip("mujoco")
    ev = evaluator("pool", "mujoco", workers=2)
    yield ev
    ev.close()


# -- registry, configs, auto --------------------------------------------------------------

@pytest.mark.slow
def test_every_evaluator_is_registered_and_its_yaml_validates():
    reg = get_registry()
    assert {"serial", "batched", "pool", "ray", "auto"} <= set(reg.names("evaluator"))
    for option in ("auto", "batched", "pool", "ray", "serial"):
        section = shipped_option("evaluator", option)
        assert section["name"] == option
        reg.config("evaluator", section["name"], section, "evaluator")


def test_auto_picks_batched_for_native_engines_and_pool_otherwise():
    from morphdev_plugins.evaluators.auto import choose
    from morphdev_plugins.evaluators.config import AutoConfig, available_cores

    assert choose(AutoConfig(), "mujoco") == ("batched", choose(AutoConfig(), "mujoco")[1])
    assert choose(AutoConfig(), "mujoco")[1].workers == available_cores() == len(os.sched_getaffinity(0))
    name, cfg = choose(AutoConfig(workers=2), "pybullet")
    assert (name, cfg.workers) == ("pool", 2)
    assert choose(AutoConfig(workers=1), "pybullet")[0] == "serial"
    assert choose(AutoConfig(workers=1), "mujoco")[0] == "batched"


def test_slices_are_contiguous_and_cover_the_population():
    assert contiguous_slices(50, 2) == [(0, 25), (25, 50)]
    assert contiguous_slices(5, 3) == [(0, 2), (2, 4), (4, 5)]
    assert contiguous_slices(1, 4) == [(0, 1)]


def test_pool_chunks_cover_the_population_in_order_and_shrink_to_single_episodes():
    assert dispatch_chunks(16, 2) == [(0, 4), (4, 7), (7, 10), (10, 12), (12, 13), (13, 14), (14, 15), (15, 16)]
    for population in (1, 2, 3, 7, 16, 50, 333):
        for workers in (2, 3, 8):
            chunks = dispatch_chunks(population, workers)
            assert chunks[0][0] == 0 and chunks[-1][1] == population
            assert all(b == c for (_, b), (c, _) in zip(chunks, chunks[1:]))  # contiguous, in order
            sizes = [b - a for a, b in chunks]
            assert min(sizes) == 1 and sizes == sorted(sizes, reverse=True)
            assert len(chunks) >= min(workers, population)  # every started worker gets one
            assert len(chunks) <= 2 * workers * (1 + np.log(population))  # few round trips
    assert dispatch_chunks(50, 1) == [(0, 50)]  # one worker: one call
    assert dispatch_chunks(0, 2) == [(0, 0)]


# -- same seed, same fitness ----------------------------------------------------------------

@pytest.mark.slow
def test_mujoco_every_evaluator_is_bitwise_serial(mujoco_pool):
    pytest.importorskip("mujoco")
    evs = {"serial": evaluator("serial", "mujoco"), "batched": evaluator("batched", "mujoco", workers=2),
           "auto": evaluator("auto", "mujoco"), "pool": mujoco_pool}
    assert evs["auto"].chosen == "batched"
    try:
        for generation, stage in enumerate((0.0, 0.7)):  # a new body: workers recompile, keep running
            b = body(4, stage)
            cands = RandomCandidates(7, b.n_controls, seed=generation)
            out = {name: ev.evaluate(b, cands) for name, ev in evs.items()}
            ref = out["serial"]
            assert np.ptp(ref.fitness) > 0  # distinct gaits, not one controller
            for name, e in out.items():
                assert np.array_equal(e.fitness, ref.fitness), name
                assert np.array_equal(e.raw.front_end, ref.raw.front_end, equal_nan=True), name
            pids = mujoco_pool.worker_pids()
            assert all(pids) and len(set(pids)) == 2
            if generation == 0:
                first = pids
        assert mujoco_pool.worker_pids() == first  # persistent workers
    finally:
        for name, ev in evs.items():
            if name != "pool":
                ev.close()


@pytest.mark.slow
def test_pybullet_pool_is_bitwise_serial():
    pytest.importorskip("pybullet")
    b = body(4, 0.3)
    cands = RandomCandidates(9, b.n_controls, seed=3)  # 6 chunks over 2 workers
    serial, pool = evaluator("serial", "pybullet"), evaluator("pool", "pybullet", workers=2)
    try:
        ref, got = serial.evaluate(b, cands), pool.evaluate(b, cands)
        assert np.array_equal(got.fitness, ref.fitness)
    finally:
        serial.close()
        pool.close()


@pytest.mark.slow
def test_dart_pool_matches_serial_within_declared_tolerance():
    pytest.importorskip("dartpy")
    from morphdev_plugins.dart import DartSimulator

    tol = DartSimulator.deterministic
    b = body(4, 0.3)
    cands = RandomCandidates(2, b.n_controls, seed=4)
    ep = EpisodeConfig(control_steps=4)
    serial, pool = evaluator("serial", "dart", ep), evaluator("pool", "dart", ep, workers=2)
    try:
        ref, got = serial.evaluate(b, cands), pool.evaluate(b, cands)
        if tol == "bitwise":
            assert np.array_equal(got.fitness, ref.fitness)
        else:
            np.testing.assert_allclose(got.fitness, ref.fitness, rtol=0, atol=float(tol))
    finally:
        serial.close()
        pool.close()


def test_closed_loop_candidates_fall_back_to_a_correct_path(mujoco_pool):
    pytest.importorskip("mujoco")
    b = body(4, 0.5)
    cands = RandomCandidates(3, b.n_controls, seed=5, open_loop=False)
    serial, batched = evaluator("serial", "mujoco"), evaluator("batched", "mujoco", workers=2)
    try:
        ref = serial.evaluate(b, cands)
        assert np.array_equal(batched.evaluate(b, cands).fitness, ref.fitness)
        assert np.array_equal(mujoco_pool.evaluate(b, cands).fitness, ref.fitness)
    finally:
        serial.close()
        batched.close()


# -- faults ---------------------------------------------------------------------------------

def _kill_worker_later(ev, index: int, delay: float, every: bool = False, stop: float = 30.0):
    """Kill worker ``index`` ``delay`` s from now; with ``every``, each of its successors too."""
    killed: list[int] = []
    done = threading.Event()

    def run():
        time.sleep(delay)
        end = time.monotonic() + stop
        while time.monotonic() < end and not done.is_set():
            pid = ev.worker_pids()[index] if len(ev.worker_pids()) > index else None
            if pid is not None and pid not in killed:
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                killed.append(pid)
                if not every:
                    return
            time.sleep(0.01)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    return done, killed


FULL = EpisodeConfig()  # full episodes, so that a slice lasts long enough to be killed in


@pytest.mark.slow
def test_pool_worker_killed_mid_generation_is_restarted_and_its_slice_rerun():
    pytest.importorskip("mujoco")
    b = body(8, 1.0)
    cands = RandomCandidates(40, b.n_controls, seed=6)
    serial, pool = evaluator("serial", "mujoco", FULL), evaluator("pool", "mujoco", FULL, workers=2)
    try:
        ref = serial.evaluate(b, cands)
        pool.evaluate(body(8, 0.9), RandomCandidates(2, b.n_controls, seed=0))  # workers up
        before = pool.worker_pids()
        done, killed = _kill_worker_later(pool, 0, delay=0.15)
        got = pool.evaluate(b, cands)
        done.set()
        assert killed == [before[0]]
        after = pool.worker_pids()
        assert after[0] != before[0] and after[1] == before[1]
        assert np.array_equal(got.fitness, ref.fitness)
        assert_gone(before[:1])  # killed and reaped: no zombie
    finally:
        serial.close()
        pool.close()
    assert_gone(before + after)


@pytest.mark.slow
def test_pool_worker_that_keeps_dying_fails_clearly_and_leaves_no_process():
    pytest.importorskip("mujoco")
    b = body(8, 1.0)
    cands = RandomCandidates(40, b.n_controls, seed=7)
    pool = evaluator("pool", "mujoco", FULL, workers=2, retries=1)
    try:
        pool.evaluate(b, RandomCandidates(2, b.n_controls, seed=0))
        done, killed = _kill_worker_later(pool, 0, delay=0.1, every=True)
        t0 = time.monotonic()
        with pytest.raises(WorkerFailed) as err:
            pool.evaluate(b, cands)
        done.set()
        time.sleep(0.05)
        assert time.monotonic() - t0 < 60
        msg = str(err.value)
        assert "worker 0" in msg and "sim=mujoco" in msg and "SIGKILL" in msg and "giving up" in msg
        assert len(killed) >= 2
        assert pool.worker_pids() == [None, None]  # the pool shut itself down
        # ... and starts afresh on the next generation
        assert pool.evaluate(b, RandomCandidates(2, b.n_controls, seed=1)).fitness.shape == (2,)
        killed += pool.worker_pids()
    finally:
        pool.close()
    assert_gone(killed)


@pytest.mark.slow
def test_pool_slice_timeout_is_bounded():
    pytest.importorskip("mujoco")
    b = body(8, 1.0)
    pool = evaluator("pool", "mujoco", FULL, workers=1, retries=0, timeout=0.05)
    try:
        t0 = time.monotonic()
        with pytest.raises(WorkerFailed, match="took longer than timeout=0.05 s"):
            pool.evaluate(b, RandomCandidates(30, b.n_controls, seed=0))
        assert time.monotonic() - t0 < 60
    finally:
        pool.close()


@pytest.mark.slow
def test_pool_reports_a_simulator_that_cannot_be_built():
    ev = get_registry().build("evaluator", "pool", {"workers": 1}, spec=SimulatorSpec("mujoco", {"integrator": "nope"}, {}))
    try:
        with pytest.raises(WorkerFailed, match=r"worker 0 .*could not build its simulator"):
            ev.simulate(body(4, 0.0), np.zeros((1, 30, 8)))
    finally:
        ev.close()


# -- Ray ------------------------------------------------------------------------------------

def test_ray_missing_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    with pytest.raises(ImportError, match=r"morphdev\[ray\]"):
        evaluator("ray", "mujoco", workers=1)


@pytest.mark.slow
def test_ray_is_bitwise_serial_and_survives_a_killed_actor():
    pytest.importorskip("ray")
    pytest.importorskip("mujoco")
    b = body(8, 1.0)
    cands = RandomCandidates(40, b.n_controls, seed=8)
    serial = evaluator("serial", "mujoco", FULL)
    ray_ev = evaluator("ray", "mujoco", FULL, workers=2)
    try:
        ref = serial.evaluate(b, cands)
        assert np.array_equal(ray_ev.evaluate(b, cands).fitness, ref.fitness)
        before = ray_ev.worker_pids()
        done, killed = _kill_worker_later(ray_ev, 0, delay=0.15)
        got = ray_ev.evaluate(b, cands)
        done.set()
        assert killed == [before[0]] and ray_ev.worker_pids()[0] != before[0]
        assert np.array_equal(got.fitness, ref.fitness)
    finally:
        serial.close()
        ray_ev.close()
