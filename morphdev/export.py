"""``python -m morphdev.export [--format mjcf|urdf] [--out FILE] [stage=<0..1>] [overrides]``

Writes the compiled body of any morphology and stage as the engine's own file: ``mjcf``, the
MuJoCo model the backend simulates (bitwise), with a keyframe holding the start state;
``urdf``, the URDF the pybullet backend loads, with a comment giving what it sets after
loading. The overrides are the main command's (``morph=octopod sim.servo=pd ...``); the
default stage is 1 (the grown body).

A format belongs to a backend (``export_formats`` on its registered factory; the built
simulator's ``export(body, format)`` writes it), so no engine is imported until a file is
asked for. Without ``--format`` the backend's own format is written (the default backend,
or the one ``sim=`` names); with it and no ``sim=``, the format's backend is used.
"""
from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
from pathlib import Path

from .exits import fail
from .config import ConfigError


def formats() -> dict[str, tuple[str, str]]:
    """Every format a registered backend exports: format -> (simulator name, file suffix)."""
    from .plugins import get_registry

    registry = get_registry()
    found: dict[str, tuple[str, str]] = {}
    for name in registry.names("simulator"):
        for fmt, suffix in getattr(registry.entry("simulator", name).factory, "export_formats", {}).items():
            found.setdefault(fmt, (name, suffix))
    return found


def _known(found: dict[str, tuple[str, str]]) -> str:
    return ", ".join(f"{fmt} (sim={sim})" for fmt, (sim, _) in sorted(found.items())) or "none"


def _stage(items: list[str]) -> tuple[float, list[str]]:
    """``stage=<x>`` (default 1) and the other overrides (replay's parser)."""
    from .replay import _stage_and_overrides

    stage, rest = _stage_and_overrides(items)
    return (1.0 if stage is None else stage), rest


def _sim_override(overrides: list[str]) -> str | None:
    """The simulator an override names (``sim=x``, also ``+sim=x`` / ``++sim=x``), the last one."""
    names = [m.group(1) for o in overrides if (m := re.fullmatch(r"\+{0,2}sim=(.+)", o))]
    return names[-1] if names else None


def _check_writable(path: Path) -> None:
    """Refuse, before any work, a path that cannot be written."""
    parent = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        fail(f"--out {path}: is a directory; give a file name")
    if not parent.is_dir():
        fail(f"--out {path}: no such directory {parent}")
    if not os.access(parent, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
        fail(f"--out {path}: cannot write there (permission denied)")


def _write(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` whole or not at all (a temporary file, then a rename)."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent if str(path.parent) else ".")
        try:
            with os.fdopen(fd, "w") as fh:
                fh.write(text)
            # mkstemp makes the file private; the export is an ordinary file (the umask's mode).
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
    except OSError as err:
        fail(f"--out {path}: cannot write it ({err.strerror or type(err).__name__})")


def export(fmt: str | None, overrides: list[str], stage: float) -> tuple[str, str, str, object]:
    """The file's text for the composed config: returns (format, simulator name, text, body).

    The file's comment names the command that writes it again (``sim=`` added if implied).
    """
    from .experiment import plan
    from .plugins import get_registry
    from .replay import compose_config

    found = formats()
    named = _sim_override(overrides)
    if fmt is not None:
        if fmt not in found:
            fail(f"--format {fmt}: unknown; known: {_known(found)}")
        if named is None:
            overrides = [f"sim={found[fmt][0]}", *overrides]
    try:
        p = plan(compose_config(overrides))
    except ConfigError as err:
        fail(str(err))
    sim_name = p.names["sim"]
    offered = getattr(get_registry().entry("simulator", sim_name).factory, "export_formats", {})
    if fmt is None:
        if not offered:
            fail(f"sim={sim_name}: exports no file; known formats: {_known(found)}")
        fmt = next(iter(offered))
    elif fmt not in offered:
        fail(f"--format {fmt} is written by sim={found[fmt][0]}, not sim={sim_name}")
    body = get_registry().entry("morphology", p.names["morph"]).factory(p.configs["morph"]).body(stage)
    source = " ".join(["python -m morphdev.export", *overrides, f"stage={stage:g}"])
    sim = p.spec().build()
    try:
        text = sim.export(body, fmt, source)
    except ConfigError as err:  # a setting no file of this format can carry
        fail(str(err))
    finally:
        sim.close()
    return fmt, sim_name, text, body


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = argparse.ArgumentParser(prog="python -m morphdev.export", description=__doc__.split("\n\n")[1])
    parser.add_argument("overrides", nargs="*", metavar="overrides",
                        help="config overrides as for python -m morphdev (morph=octopod sim.servo=pd ...); stage=<0..1>")
    parser.add_argument("--format", metavar="FORMAT", help="mjcf (MuJoCo) or urdf (pybullet); default: the backend's own")
    parser.add_argument("--out", type=Path, metavar="FILE",
                        help="the file to write (default: <body>-stage<stage><suffix> here)")
    args = parser.parse_args(argv)
    stage, overrides = _stage(args.overrides)
    if args.format is not None and args.format not in formats():
        fail(f"--format {args.format}: unknown; known: {_known(formats())}")
    if args.out is not None:
        _check_writable(args.out)
    fmt, sim_name, text, body = export(args.format, overrides, stage)
    out = args.out or Path(f"{body.name}-stage{stage:g}{formats()[fmt][1]}")
    if args.out is None:
        _check_writable(out)
    _write(out, text)
    print(f"wrote {out}: {body.name} at stage {stage:g} as {fmt} (sim={sim_name}); "
          f"the comment at its top says how to run the framework's episode on it")
    return 0


if __name__ == "__main__":
    sys.exit(main())
