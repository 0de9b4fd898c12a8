"""The core imports no physics engine and no learning library."""
import subprocess
import sys

import pytest

HEAVY = ["mujoco", "pybullet", "dartpy", "neat", "MultiNEAT", "torch", "cma", "rerun", "ray", "mlflow", "tensorboard",
         "tensorboardX"]


@pytest.mark.slow
def test_import_morphdev_loads_no_engine():
    code = (
        "import sys, morphdev, morphdev.experiment, morphdev.plugins, morphdev.evaluator, morphdev.precheck, morphdev.resume, morphdev.exits\n"
        "from morphdev.plugins import get_registry\n"
        "get_registry()\n"  # loading every plugin's entry point must stay light too
        f"print([m for m in {HEAVY!r} if m in sys.modules])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout
