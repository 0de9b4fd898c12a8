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


# What a pip install with --no-build-isolation needs from the test venv: pip and setuptools.
INSTALLERS = ("pip", "setuptools", "_distutils_hack", "pkg_resources")


def _fresh_venv(tmp: Path, name: str) -> Path:
    """A new venv without pip that sees only the test venv's pip and setuptools (links in a
    folder of their own on its path): nothing of morphdev is installed in it."""
    venv = tmp / name
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    target = next((venv / "lib").glob("python3*/site-packages"))
    tools = tmp / f"{name}-installers"
    tools.mkdir()
    for where in (Path(p) for p in site.getsitepackages() if "site-packages" in p):
        for item in where.iterdir():
            top = item.name.split("-")[0] if item.name.endswith(".dist-info") else item.name
            if top in INSTALLERS and not (tools / item.name).exists():
                (tools / item.name).symlink_to(item)
    (target / "zz_installers.pth").write_text(f"{tools}\n")
    return venv / "bin" / "python"


def _makefile_build_env() -> dict:
    """The environment the Makefile's install runs with (its QUIET_BUILD line)."""
    import re

    line = re.search(r"^QUIET_BUILD\s*:=\s*(\w+)=\"([^\"]*)\"$", (ROOT / "Makefile").read_text(), flags=re.M)
    assert line, "the Makefile's QUIET_BUILD line"
    return {line.group(1): line.group(2)}


# A line in which setuptools (through pip) shows a warning: "SetuptoolsDeprecationWarning: ...",
# "_Warning: Package ... is absent", "InformationOnly: Editable installation." (pip 23 -v), or
# "BuildBackendWarning: ..." (pip 25 and later show backend warnings even with -q).
WARNING_LINE = r"\b\w*(Warning|InformationOnly):"


@pytest.mark.slow
def test_a_fresh_editable_install_prints_no_packaging_warning(tmp_path):
    """``pip install -e .`` into a fresh venv, as the Makefile runs it, prints a few lines and
    no warning; verbose (pip then shows what setuptools prints while it builds), not one
    warning line either. Without the Makefile's filter, setuptools' one message about editable
    installs is there (and only it)."""
    import os
    import re

    # A user's shell: no pip configuration of this machine's, bytecode written (setuptools
    # warns when it is switched off).
    env = {k: v for k, v in os.environ.items() if not k.startswith("PIP_") and k != "PYTHONDONTWRITEBYTECODE"}
    env["PIP_CONFIG_FILE"] = os.devnull
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"

    def install(venv: str, *flags: str, extra: dict | None = None) -> list[str]:
        python = _fresh_venv(tmp_path, venv)
        out = subprocess.run([str(python), "-m", "pip", "install", "--no-deps", "--no-build-isolation", "-e", str(ROOT),
                              *flags], capture_output=True, text=True, env={**env, **(extra or {})}, cwd=tmp_path,
                             timeout=600)
        assert out.returncode == 0, out.stderr[-3000:]
        return (out.stdout + out.stderr).splitlines()

    make = _makefile_build_env()
    shown = install("plain", extra=make)
    # pip's own progress: obtaining, three build steps (started, finished), the wheel, installing
    assert shown[-1].startswith("Successfully installed morphdev") and len(shown) <= 16, "\n".join(shown)
    assert not any(re.search(WARNING_LINE, line) or "warning" in line.lower() for line in shown), "\n".join(shown)
    verbose = install("verbose", "-v", extra=make)
    assert any("running build_py" in line for line in verbose), "\n".join(verbose[-40:])
    warnings = [line for line in verbose if re.search(WARNING_LINE, line) or "deprecat" in line.lower()]
    assert not warnings, "\n".join(warnings[:20])
    unfiltered = [line for line in install("unfiltered", "-v") if re.search(WARNING_LINE, line)]
    assert len(unfiltered) == 1 and "Editable installation." in unfiltered[0], "\n".join(unfiltered)
