"""The Hydra config tree, and the option files the plugins ship, are found from a built wheel
as well as from the editable install."""
import site
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_editable_install_finds_the_config_tree():
    import morphdev_conf

    assert Path(morphdev_conf.__file__).parent == ROOT / "conf"
    assert (ROOT / "conf" / "config.yaml").exists()


@pytest.fixture(scope="module")
def wheel_python(tmp_path_factory):
    """A fresh venv holding morphdev installed from a wheel (dependencies from the test venv)."""
    tmp = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(tmp), str(ROOT)],
                   check=True, capture_output=True)
    wheel = next(tmp.glob("morphdev-*.whl"))
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    target = next((venv / "lib").glob("python3*/site-packages"))
    with zipfile.ZipFile(wheel) as zf:
        zf.extractall(target)  # installing a wheel is unpacking it (no scripts needed here)
    # The engines and libraries come from the test venv's site-packages, appended after the
    # wheel so the wheel's morphdev shadows the editable one.
    deps = [p for p in site.getsitepackages() if "site-packages" in p]
    (target / "zz_test_deps.pth").write_text("\n".join(deps) + "\n")
    return venv / "bin" / "python", target


@pytest.mark.slow
def test_wheel_holds_the_config_tree_and_runs(wheel_python, tmp_path):
    python, target = wheel_python
    assert (target / "morphdev_conf" / "config.yaml").exists()
    assert (target / "morphdev_conf" / "experiment" / "paper.yaml").exists()
    assert (target / "morphdev_plugins" / "legged" / "conf" / "morph" / "octopod.yaml").exists()
    where = subprocess.run([str(python), "-c", "import morphdev_conf, morphdev; print(morphdev_conf.__file__); print(morphdev.__file__)"],
                           capture_output=True, text=True, check=True, cwd=tmp_path).stdout.split()
    assert all(str(target) in w for w in where), where
    run = tmp_path / "run"
    out = subprocess.run([str(python), "-m", "morphdev", "morph=hexapod", "generations=1", "learner.population=4",
                          f"hydra.run.dir={run}"], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert out.returncode == 0, out.stderr
    assert (run / "history.csv").exists() and (run / ".hydra" / "config.yaml").exists()
