"""``evaluator=ray`` on a real two-node Ray cluster: episodes on both nodes, results bitwise
those of ``evaluator=serial``, and a node killed mid-run without losing anything.

Each node has one CPU and the evaluator one single-CPU actor per cluster CPU, so Ray must
place one actor on each node; the evaluator's closing line names the nodes that ran
episodes, and the test checks them against the nodes it started.
"""
from __future__ import annotations

import re
import subprocess
import sys
import time

from tests.cluster.ray_nodes import RayCluster
from tests.conftest import run_cli
from tests.reliability.test_resume import history

TINY = ["morph=quadruped", "learner.population=6", "generations=3", "seed=3", "progress=false", "record=false"]
# The run whose node is killed is longer, so that the node dies with generations left to run.
LONGER = ["morph=quadruped", "learner.population=24", "generations=8", "seed=3", "progress=false", "record=false"]
STATS = re.compile(r"^morphdev: evaluator=ray ran (\d+) episodes on (\d+) node\(s\): (.*)$", re.M)


def node_episodes(stdout: str) -> dict[str, int]:
    """Node id -> episodes, from the evaluator's closing line."""
    found = STATS.search(stdout)
    assert found, stdout[-2000:]
    return {node: int(n) for n, node in re.findall(r"(\d+) on node ([0-9a-f]{56})", found.group(3))}


def same_run(a, b) -> None:
    assert history(a) == history(b)
    assert (a / "best.json").read_text() == (b / "best.json").read_text()


def history_rows(run) -> int:
    try:
        return len((run / "history.csv").read_text().splitlines()) - 1
    except FileNotFoundError:
        return 0


def run_and_kill_node(cluster: RayCluster, node: int, run_dir, cwd) -> tuple[int, str, str]:
    """The LONGER run on the cluster, node ``node`` killed once generation 0 is saved."""
    run = subprocess.Popen([sys.executable, "-m", "morphdev", *LONGER, "evaluator=ray",
                            f"evaluator.address={cluster.address}", f"hydra.run.dir={run_dir}"],
                           cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 180
        while history_rows(run_dir) < 1:
            assert run.poll() is None and time.monotonic() < deadline, run.communicate()[1][-3000:]
            time.sleep(0.01)
        cluster.kill(node)  # generation 1 is running: the node dies with it, raylet and all
        out, err = run.communicate(timeout=240)
    finally:
        if run.poll() is None:
            run.kill()
            run.communicate()
    return run.returncode, out, err


def test_episodes_run_on_both_nodes_bitwise_serial_and_survive_a_killed_node(tmp_path):
    serial, small, killed, straight = (tmp_path / d for d in ("serial", "small", "killed", "straight"))
    assert run_cli(*TINY, "evaluator=serial", f"hydra.run.dir={serial}", cwd=tmp_path).returncode == 0
    assert run_cli(*LONGER, "evaluator=serial", f"hydra.run.dir={straight}", cwd=tmp_path).returncode == 0
    cluster = RayCluster(workers=1, cpus=1)
    try:
        cluster.start()
        head, worker = cluster.node_id(0), cluster.node_id(1)
        done = run_cli(*TINY, "evaluator=ray", f"evaluator.address={cluster.address}", f"hydra.run.dir={small}",
                       cwd=tmp_path)
        assert done.returncode == 0, done.stderr[-3000:]
        # 6 episodes a generation in two slices of 3, one slice on each node, 3 generations
        assert node_episodes(done.stdout) == {head: 9, worker: 9}
        same_run(small, serial)

        code, out, err = run_and_kill_node(cluster, 1, killed, tmp_path)
        assert code == 0, err[-3000:]
        # one line on stderr, and it names the node that died
        assert len(err.splitlines()) == 1 and "left the cluster" in err and worker in err, err[-3000:]
        episodes = node_episodes(out)
        assert set(episodes) <= {head, worker} and sum(episodes.values()) == 24 * 8
        assert episodes[head] > 24 * 8 // 2  # the head took over the dead node's share
        same_run(killed, straight)  # nothing lost: every generation, bitwise the serial run's
    finally:
        left = cluster.stop()
    assert not left, left  # the nodes took every process of theirs with them, actors included
