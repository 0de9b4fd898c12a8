"""The cluster tests run real engines: a multi-node Ray cluster the test starts on a loopback
address, and a SLURM queue (munged, slurmctld, slurmd) on localhost.

``make cluster-test`` starts the SLURM daemons (``tests/cluster/slurm_up.sh``), sets
``MORPHDEV_CLUSTER_TESTS=1`` and ``SLURM_CONF``, runs these tests and stops the daemons.
Anywhere else (``make test``) they are skipped with one line: the daemons are not there,
and the Ray cluster would cost the suite a minute on a small machine.
"""
from __future__ import annotations

import os
import subprocess

import pytest

ENABLED = os.environ.get("MORPHDEV_CLUSTER_TESTS") == "1"
REASON = ("cluster tests: no SLURM daemons or Ray cluster here; `make cluster-test` starts them "
          "(root, Debian) and runs these tests")


class _Skipped(pytest.Module):
    """A cluster test module outside ``make cluster-test``: skipped before it is imported."""

    def collect(self):
        # Raised here, so that every module's skip has this one location and the summary
        # folds them into a single line.
        pytest.skip(REASON)


def pytest_pycollect_makemodule(module_path, parent):
    if not ENABLED:
        return _Skipped.from_parent(parent, path=module_path)
    return None


@pytest.fixture(scope="session")
def slurm() -> str:
    """The SLURM_CONF of the running test cluster; fails (not skips) when it does not answer,
    because ``make cluster-test`` has just started it."""
    conf = os.environ.get("SLURM_CONF", "")
    assert conf and os.path.exists(conf), "SLURM_CONF is not set to a config: start the cluster with slurm_up.sh"
    ping = subprocess.run(["scontrol", "ping"], capture_output=True, text=True, timeout=60)
    assert "UP" in ping.stdout, f"the SLURM controller of {conf} does not answer:\n{ping.stdout}{ping.stderr}"
    return conf
