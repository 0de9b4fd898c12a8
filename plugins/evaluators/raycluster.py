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
names the actor, its pid and node, and the engine. An actor whose node has left the cluster
(the machine died, the node was stopped) is not recreated: its slice runs again on another
actor, the run continues on the actors left (one line on stderr says so), and only when
none is left does :class:`~.slices.WorkerFailed` stop the run. Episodes are deterministic,
so which actor ran a slice never changes a result.

:meth:`RayEvaluator.stats` tells where the episodes ran (per Ray node id); joined to a
cluster, the evaluator prints that as one line when it closes.
"""
from __future__ import annotations

import dataclasses
import os
import sys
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

    def ready(self) -> dict:
        """Where this actor runs: pid, host name, Ray node id and the node's address."""
        import socket

        import ray

        context = ray.get_runtime_context()
        return {"pid": os.getpid(), "host": socket.gethostname(), "node": context.get_node_id(),
                "ip": ray.util.get_node_ip_address()}

    def simulate(self, body: Body, targets: np.ndarray, growth: tuple | None = None):
        if growth is None:
            return result_to_arrays(self.sim.simulate_batch(body, np.asarray(targets), threads=1))
        from morphdev.simulator import GrowthPlan

        plan = GrowthPlan.from_arrays(growth)
        return result_to_arrays(self.sim.simulate_batch(body, np.asarray(targets), threads=1, growth=plan))


class RayEvaluator(Evaluator):
    """Ray actors as workers; see the module docstring."""

    def __init__(self, config: RayConfig, spec: SimulatorSpec):
        super().__init__(config, spec)
        self._ray = import_ray()
        self._spec = dataclasses.asdict(spec)
        self._actors: list[Any] = []
        self._where: list[dict] = []
        self._own_ray = False
        self._episodes: dict[str, int] = {}  # Ray node id -> episodes run there
        self._node_ip: dict[str, str] = {}
        self._lost_nodes: list[str] = []
        self.workers = 0

    # -- cluster and actors ----------------------------------------------------------
    def _init(self) -> None:
        ray = self._ray
        if not ray.is_initialized():
            address = self.config.address or None
            # A private Ray's workers print here; a cluster's nodes keep their logs in the
            # cluster's session logs (forwarded, every node's daemons would print here too).
            kwargs: dict[str, Any] = {"include_dashboard": False, "logging_level": "ERROR",
                                      "log_to_driver": address is None}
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

    def _start(self, indices: list[int], again: bool = False) -> None:
        """Start the actors ``indices``; ``again``: each on the node its predecessor ran on.

        A recreated actor is pinned to its old node: where a worker process died, that node
        has the CPU it freed; where the whole node is gone, the cluster refuses the actor as
        soon as it has marked the node dead, instead of it waiting for a CPU that is gone.
        """
        ray = self._ray
        for i in indices:
            remote = self._remote
            if again and self._where[i]["node"] != "?":
                from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

                remote = remote.options(scheduling_strategy=NodeAffinitySchedulingStrategy(
                    node_id=self._where[i]["node"], soft=False))
            self._actors[i] = remote.remote(self._spec)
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
            self._node_ip[w["node"]] = w["ip"]

    def _ensure_started(self) -> None:
        if not self._actors:
            self._init()
            self._actors = [None] * self.workers
            self._where = [{"pid": None, "host": "?", "node": "?", "ip": "?"}] * self.workers
            self._start(list(range(self.workers)))

    def worker_pids(self) -> list[int | None]:
        """The pid of each actor's process (on its node); for diagnostics and fault tests."""
        return [w["pid"] for w in self._where]

    def stats(self) -> dict:
        """Where the episodes ran: ``nodes`` maps each Ray node id to its address and the
        episodes run there; ``lost_nodes`` lists the nodes that left the cluster meanwhile."""
        return {"nodes": {node: {"ip": self._node_ip.get(node, "?"), "episodes": n}
                          for node, n in self._episodes.items()},
                "lost_nodes": list(self._lost_nodes), "actors": len(self._actors)}

    def _label(self, i: int) -> str:
        w = self._where[i]
        return f"evaluator=ray: actor {i} (pid {w['pid']} on {w['host']}, node {w['node']}, sim={self.spec.name})"

    def _node_lost(self, i: int) -> bool:
        """Has the cluster marked actor ``i``'s node dead?

        Ray may find the actor unreachable a moment before its node is marked dead: then
        this says no, the actor is recreated on its node (see :meth:`_start`), which the
        cluster refuses once the node is marked dead, and the next look finds it lost.
        """
        alive = {n["NodeID"] for n in self._ray.nodes() if n.get("Alive")}
        return self._where[i]["node"] not in alive

    def _drop(self, i: int, episodes: tuple[int, int]) -> int:
        """Retire actor ``i`` (its node is gone); return the live actor that takes its slice."""
        node = self._where[i]["node"]
        self._actors[i] = None
        live = [j for j, actor in enumerate(self._actors) if actor is not None]
        if not live:
            raise WorkerFailed(f"{self._label(i)}: its node left the cluster while running episodes "
                               f"{episodes[0]}..{episodes[1] - 1}, and no actor is left on any other node")
        if node not in self._lost_nodes:
            self._lost_nodes.append(node)
            print(f"morphdev: evaluator=ray: node {node} ({self._node_ip.get(node, '?')}) left the cluster; "
                  f"its episodes run again on the other nodes, the run continues on {len(live)} actor(s)",
                  file=sys.stderr, flush=True)
        return live[i % len(live)]

    # -- one generation ---------------------------------------------------------------
    def simulate(self, body: Body, targets: np.ndarray, growth=None) -> BatchResult:
        ray = self._ray
        self._ensure_started()
        targets = np.ascontiguousarray(targets, dtype=np.float64)
        slices = contiguous_slices(len(targets), self.workers)
        body_ref = ray.put(body)  # one copy in the object store for every actor

        def submit(actor: int, s: int):
            a, b = slices[s]
            if growth is None:
                return self._actors[actor].simulate.remote(body_ref, targets[a:b])
            return self._actors[actor].simulate.remote(body_ref, targets[a:b], growth.part(a, b).arrays())

        owner = list(range(len(slices)))  # the actor running each slice
        refs = [submit(s, s) for s in range(len(slices))]
        results = []
        for s, ref in enumerate(refs):
            failures = 0
            while True:
                i = owner[s]
                try:
                    results.append(ray.get(ref, timeout=self.config.timeout))
                    node = self._where[i]["node"]
                    self._episodes[node] = self._episodes.get(node, 0) + slices[s][1] - slices[s][0]
                    break
                except (ray.exceptions.RayActorError, ray.exceptions.GetTimeoutError,
                        ray.exceptions.ObjectLostError) as err:
                    if not isinstance(err, ray.exceptions.GetTimeoutError) and self._node_lost(i):
                        owner[s] = self._drop(i, slices[s])
                        ref = submit(owner[s], s)
                        failures = 0  # a new actor: the retries count afresh for it
                        continue
                    why = ("timed out after timeout={:g} s".format(self.config.timeout)
                           if isinstance(err, ray.exceptions.GetTimeoutError) else "died")
                    failures += 1
                    a, b = slices[s]
                    if failures > self.config.retries:
                        raise WorkerFailed(
                            f"{self._label(i)} {why} while running episodes {a}..{b - 1}; it was "
                            f"recreated {self.config.retries} time(s) for this slice; giving up") from None
                    ray.kill(self._actors[i], no_restart=True)
                    try:
                        self._start([i], again=True)
                    except WorkerFailed:
                        # The old ref fails again at once: as a lost node's (the usual cause:
                        # its actor was unreachable before the cluster marked the node dead),
                        # or as the next failure.
                        continue
                    ref = submit(i, s)
                except ray.exceptions.RayTaskError as err:  # the simulator raised: a bug, not a fault
                    raise RuntimeError(f"{self._label(i)} raised while simulating:\n{err}") from None
        if None in self._actors:  # the next generation's slices go to the actors left
            keep = [i for i, actor in enumerate(self._actors) if actor is not None]
            self._actors = [self._actors[i] for i in keep]
            self._where = [self._where[i] for i in keep]
            self.workers = len(keep)
        return arrays_to_result(results)

    def close(self) -> None:
        """Kill the actors; shut Ray down if this evaluator started it. Joined to a cluster,
        print where the episodes ran (one line)."""
        ray = self._ray
        for actor in self._actors:
            if actor is not None:
                try:
                    ray.kill(actor, no_restart=True)
                except Exception:
                    pass
        self._actors = []
        nodes = self.stats()["nodes"]
        if self.config.address and nodes:
            where = ", ".join(f"{n['episodes']} on node {node} ({n['ip']})" for node, n in nodes.items())
            print(f"morphdev: evaluator=ray ran {sum(n['episodes'] for n in nodes.values())} episodes on "
                  f"{len(nodes)} node(s): {where}", flush=True)
        if self._own_ray and ray.is_initialized():
            ray.shutdown()
            self._own_ray = False
        super().close()
