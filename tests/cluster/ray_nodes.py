"""A real multi-node Ray cluster on this machine, on a loopback address, for the tests.

Each node is its own ``ray start --block`` process in its own session, so a node can be
killed as a machine dies and the cluster torn down without ``ray stop``, which would also
stop every other Ray on the machine. A node's processes are its process group (raylet,
agents) and the raylet's children, the actor workers, which run in sessions of their own;
killing or stopping a node takes both, and :meth:`RayCluster.stop` reports any process of
the cluster still alive afterwards.

The address is 127.0.0.2, not 127.0.0.1: Ray replaces "127.0.0.1" and "localhost" (in
``--node-ip-address`` and ``--address``) with the machine's outward address, while any other
address of the loopback block 127.0.0.0/8 is taken as given.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import psutil

IP = "127.0.0.2"
RAY = str(Path(sys.executable).with_name("ray"))
# The head marks a node dead after health_check_failure_threshold failed checks; Ray's
# defaults give a node a long grace, these a short one that still allows a busy
# raylet a few slow answers. No metrics: nothing here reads them.
SYSTEM_CONFIG = {"health_check_period_ms": 1000, "health_check_timeout_ms": 2000,
                 "health_check_failure_threshold": 5, "enable_metrics_collection": False}


def free_port() -> int:
    """A TCP port nobody listens on now (the small race until Ray binds it is accepted)."""
    with socket.socket() as s:
        s.bind((IP, 0))
        return s.getsockname()[1]


def _node_ports() -> list[str]:
    # Every per-node port Ray would otherwise take from a fixed default (two nodes on one
    # machine would collide on those); the rest Ray picks at random already.
    return [f"--node-manager-port={free_port()}", f"--object-manager-port={free_port()}",
            f"--metrics-export-port={free_port()}", f"--runtime-env-agent-port={free_port()}",
            f"--dashboard-agent-listen-port={free_port()}", f"--dashboard-agent-grpc-port={free_port()}"]


class RayCluster:
    """``ray start --head`` plus ``workers`` more nodes, ``cpus`` CPUs each, on :data:`IP`."""

    def __init__(self, workers: int = 1, cpus: int = 1):
        # A short path: Ray's unix sockets live below it, and a socket path has ~107 bytes.
        self.temp_dir = tempfile.mkdtemp(prefix="mdray", dir="/tmp")
        self.port = free_port()
        self.address = f"{IP}:{self.port}"
        self.cpus = cpus
        self.nodes: list[subprocess.Popen] = []
        self._n = workers + 1

    def _start_node(self, *args: str) -> subprocess.Popen:
        log = open(Path(self.temp_dir) / f"node{len(self.nodes)}.log", "w")
        proc = subprocess.Popen(
            [RAY, "start", "--block", f"--node-ip-address={IP}", f"--num-cpus={self.cpus}",
             "--object-store-memory=100000000", "--disable-usage-stats", *_node_ports(), *args],
            stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
            env={**os.environ, "RAY_USAGE_STATS_ENABLED": "0"})
        log.close()
        self.nodes.append(proc)
        return proc

    def start(self, timeout: float = 120) -> "RayCluster":
        """Start the head and the other nodes; return once all of them are alive."""
        self._start_node("--head", f"--port={self.port}", "--include-dashboard=false",
                         f"--temp-dir={self.temp_dir}", f"--system-config={json.dumps(SYSTEM_CONFIG)}")
        for _ in range(self._n - 1):
            self._start_node(f"--address={self.address}")
        deadline = time.monotonic() + timeout
        while len(self.alive_node_ids()) < self._n:
            dead = [p.args[2:4] for p in self.nodes if p.poll() is not None]
            if dead or time.monotonic() > deadline:
                raise RuntimeError(f"Ray cluster at {self.address} did not come up ({dead or 'timeout'}):\n"
                                   + self.logs()[-3000:])
            time.sleep(1)
        return self

    def alive_node_ids(self) -> list[str]:
        """The ids of the nodes ``ray status`` lists as active."""
        try:
            out = subprocess.run([RAY, "status", f"--address={self.address}"], capture_output=True, text=True,
                                 timeout=60).stdout
        except subprocess.TimeoutExpired:
            return []
        active = out.split("Active:", 1)[-1].split("Pending:", 1)[0] if "Active:" in out else ""
        return re.findall(r"node_([0-9a-f]{56})", active)

    def node_id(self, index: int) -> str:
        """The Ray node id of node ``index`` (0 is the head), read from its raylet's command line."""
        for proc in self._processes(index):
            cmd = " ".join(_cmdline(proc))
            found = re.search(r"--node_id=([0-9a-f]{56})", cmd)
            if found:
                return found.group(1)
        raise RuntimeError(f"no raylet of node {index} found")

    def kill(self, index: int) -> None:
        """Kill node ``index`` at once, as if its machine died: SIGKILL to all its processes."""
        procs = self._processes(index)
        for proc in procs:
            with _ignore_gone():
                proc.kill()
        self.nodes[index].wait(timeout=30)
        _wait_gone(procs, within=30)

    def logs(self) -> str:
        return "".join(p.read_text(errors="replace") for p in sorted(Path(self.temp_dir).glob("node*.log")))

    def stop(self) -> list[str]:
        """Stop every node (SIGTERM, then SIGKILL), remove the temp dir; return the command
        lines of the cluster's processes still alive after that (none, if all went well)."""
        procs = [p for i in range(len(self.nodes)) for p in self._processes(i)]
        for proc in reversed(self.nodes):  # the other nodes first: they leave the head cleanly
            with _ignore_gone():
                os.killpg(proc.pid, signal.SIGTERM)
        # A short grace only: `ray start --block` and the head's daemons outlast SIGTERM.
        alive = _wait_gone(procs, within=3)
        for proc in alive:
            with _ignore_gone():
                proc.kill()
        alive = _wait_gone(alive, within=20)
        for proc in self.nodes:
            proc.wait(timeout=20)
        left = alive + [p for p in _wait_gone(list(psutil.process_iter()), within=0)
                        if p not in alive and self._mine(p)]
        shutil.rmtree(self.temp_dir, ignore_errors=True)
        return [" ".join(_cmdline(p))[:120] or str(p.pid) for p in left]

    def _processes(self, index: int) -> list[psutil.Process]:
        """Node ``index``'s processes: its process group and every descendant of its raylet."""
        group = []
        for proc in psutil.process_iter():
            with _ignore_gone():
                if os.getpgid(proc.pid) == self.nodes[index].pid:
                    group.append(proc)
        out = {p.pid: p for p in group}
        for proc in group:
            with _ignore_gone():
                out.update((c.pid, c) for c in proc.children(recursive=True))
        return list(out.values())

    def _mine(self, proc: psutil.Process) -> bool:
        cmd = " ".join(_cmdline(proc))
        return self.temp_dir in cmd or f"--gcs-address={self.address}" in cmd

    def __enter__(self) -> "RayCluster":
        try:
            return self.start()
        except BaseException:
            self.stop()
            raise

    def __exit__(self, *exc) -> None:
        self.stop()


def _wait_gone(procs: list[psutil.Process], within: float) -> list[psutil.Process]:
    """Those of ``procs`` still running after ``within`` seconds (a zombie counts as gone:
    it runs nothing, and only its parent can reap it)."""
    deadline = time.monotonic() + within
    while True:
        alive = []
        for proc in procs:
            try:
                if proc.is_running() and proc.status() != psutil.STATUS_ZOMBIE:
                    alive.append(proc)
            except psutil.Error:
                pass
        if not alive or time.monotonic() >= deadline:
            return alive
        time.sleep(0.2)


def _cmdline(proc: psutil.Process) -> list[str]:
    try:
        return proc.cmdline()
    except psutil.Error:
        return []


class _ignore_gone:
    """Ignore a process that is already gone (a race with its own exit)."""

    def __enter__(self):
        return self

    def __exit__(self, kind, err, tb):
        return kind is not None and issubclass(kind, (ProcessLookupError, psutil.NoSuchProcess, psutil.ZombieProcess))
