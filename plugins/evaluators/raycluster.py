"""``evaluator=ray``: the population's slices over Ray actors, one simulator per actor.

Ray is an optional extra (``pip install 'morphdev[ray]'``), imported only when this
evaluator starts. ``address: ''`` starts a private local Ray with ``num_cpus=workers`` (no
dashboard) and shuts it down in ``close()``; ``address: auto`` (or ``ray://host:port``)
joins a running cluster, where every node needs morphdev and the engine installed. Each
actor rebuilds its simulator from the :class:`~morphdev.evaluator.SimulatorSpec` (plain
data) and keeps it, with its compiled-model cache, for the whole run. Actor ``i`` gets the
contiguous slice ``i`` of the targets; the targets array goes through Ray's object store.

Faults: ``ray.get`` is bounded by ``timeout``. An actor that dies (or hangs) is killed,
recreated and given its slice again, ``retries`` times; then :class:`~.slices.WorkerFailed`
names the actor, its pid and node, and the engine.
"""
from __future__ import annotations

import dataclasses
import os
import time
from typing import Any

import numpy as np

from morphdev.body import Body
from morphdev.evaluator import Evaluator, SimulatorSpec
from morphdev.simulator import BatchResult

from .config import RayConfig, resolve_workers
from .slices import WorkerFailed, arrays_to_result, contiguous_slices, result_to_arrays


def import_ray():
    """``ray``, or an ImportError that says which extra installs it."""
    try:
        import ray
    except ImportError as err:
        raise ImportError(
            "evaluator=ray needs Ray, an optional extra: pip install 'morphdev[ray]' "
            f"(or choose evaluator=pool) [{err}]") from None
    return ray


class SimulatorActor:
    """The body of a Ray actor: one simulator, built once from plain data."""

    def __init__(self, spec: dict):
        self.sim = SimulatorSpec(**spec).build()

    def ready(self) -> tuple[int, str]:
        import socket

        return os.getpid(), socket.gethostname()

    def simulate(self, body: Body, targets: np.ndarray):
        return result_to_arrays(self.sim.simulate_batch(body, np.asarray(targets), threads=1))


class RayEvaluator(Evaluator):
    """Ray actors as workers; see the module docstring."""

    def __init__(self, config: RayConfig, spec: SimulatorSpec):
        super().__init__(config, spec)
        self._ray = import_ray()
        self._spec = dataclasses.asdict(spec)
        self._actors: list[Any] = []
        self._where: list[tuple[int, str]] = []
        self._own_ray = False
        self.workers = 0

    # -- cluster and actors ----------------------------------------------------------
    def _init(self) -> None:
        ray = self._ray
        if not ray.is_initialized():
            address = self.config.address or None
            kwargs: dict[str, Any] = {"include_dashboard": False, "logging_level": "ERROR",
                                      "log_to_driver": True}
            if address is None:
                kwargs["num_cpus"] = resolve_workers(self.config.workers)
            ray.init(address=address, **kwargs)
            self._own_ray = True
        if self.config.workers > 0:
            self.workers = self.config.workers
        elif self.config.address:
            self.workers = max(1, int(ray.cluster_resources().get("CPU", 1)))
        else:
            self.workers = resolve_workers(0)
        self._remote = ray.remote(num_cpus=1, max_restarts=0, max_task_retries=0)(SimulatorActor)

    def _start(self, indices: list[int]) -> None:
        ray = self._ray
        for i in indices:
            self._actors[i] = self._remote.remote(self._spec)
        refs = [self._actors[i].ready.remote() for i in indices]
        try:
            where = ray.get(refs, timeout=self.config.start_timeout)
        except ray.exceptions.GetTimeoutError:
            raise WorkerFailed(
                f"evaluator=ray: actors {indices} (sim={self.spec.name}) did not start within "
                f"start_timeout={self.config.start_timeout:g} s (are there {len(indices)} free CPUs?)") from None
        except ray.exceptions.RayError as err:
            raise WorkerFailed(f"evaluator=ray: actors {indices} could not build sim={self.spec.name}:\n{err}") from None
        for i, w in zip(indices, where):
            self._where[i] = w

    def _ensure_started(self) -> None:
        if not self._actors:
            self._init()
            self._actors = [None] * self.workers
            self._where = [(None, "?")] * self.workers
            self._start(list(range(self.workers)))

    def worker_pids(self) -> list[int | None]:
        """The pid of each actor's process (on its node); for diagnostics and fault tests."""
        return [w[0] for w in self._where]

    def _label(self, i: int) -> str:
        pid, node = self._where[i]
        return f"evaluator=ray: actor {i} (pid {pid} on {node}, sim={self.spec.name})"

    # -- one generation ---------------------------------------------------------------
    def simulate(self, body: Body, targets: np.ndarray) -> BatchResult:
        ray = self._ray
        self._ensure_started()
        targets = np.ascontiguousarray(targets, dtype=np.float64)
        slices = contiguous_slices(len(targets), self.workers)
        body_ref = ray.put(body)  # one copy in the object store for every actor

        def submit(i: int):
            a, b = slices[i]
            return self._actors[i].simulate.remote(body_ref, targets[a:b])

        refs = [submit(i) for i in range(len(slices))]
        results = []
        for i, ref in enumerate(refs):
            failures = 0
            while True:
                try:
                    results.append(ray.get(ref, timeout=self.config.timeout))
                    break
                except (ray.exceptions.RayActorError, ray.exceptions.GetTimeoutError) as err:
                    why = ("timed out after timeout={:g} s".format(self.config.timeout)
                           if isinstance(err, ray.exceptions.GetTimeoutError) else "died")
                    failures += 1
                    a, b = slices[i]
                    if failures > self.config.retries:
                        raise WorkerFailed(
                            f"{self._label(i)} {why} while running episodes {a}..{b - 1}; it was "
                            f"recreated {self.config.retries} time(s) for this slice; giving up") from None
                    ray.kill(self._actors[i], no_restart=True)
                    try:
                        self._start([i])
                    except WorkerFailed:
                        continue  # the old ref fails again at once and counts as the next failure
                    ref = submit(i)
                except ray.exceptions.RayTaskError as err:  # the simulator raised: a bug, not a fault
                    raise RuntimeError(f"{self._label(i)} raised while simulating:\n{err}") from None
        return arrays_to_result(results)

    def close(self) -> None:
        """Kill the actors; shut Ray down if this evaluator started it."""
        ray = self._ray
        for actor in self._actors:
            if actor is not None:
                try:
                    ray.kill(actor, no_restart=True)
                except Exception:
                    pass
        self._actors = []
        if self._own_ray and ray.is_initialized():
            ray.shutdown()
            self._own_ray = False
        super().close()
