"""``python -m morphdev.check [morph=<option>] [stage=<0..1>] [overrides] [--sims a,b] [--image FILE]``.

What a morphology's author checks before a run, as backend authors have the conformance
suite: the body at the given stage (default: stages 0 and 1) described from its data (links,
joints, controls, total mass, where its lowest point starts), then, on every engine that can
run here, whether it stands for a second on zero targets (its height held, no drift, no
tilt), and a picture of the start pose and of the body after that second.

The config is composed and validated as the main command does it (the same one-line errors),
which checks the body's start pose (:mod:`morphdev.bodycheck`) before anything is simulated.
An engine that cannot run here (its library not installed) is named and left out. Exit code
0 when the body stands on every engine that ran, 1 when it does not on one, 2 on bad input.
"""
from __future__ import annotations

import argparse
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .bodycheck import check_body, lowest_point
from .config import ConfigError
from .exits import fail

#: How long the body is left standing on zero targets (s).
STAND_SECONDS = 1.0
#: Standing: the root ends within this of its start height less the start clearance (m) ...
HEIGHT_TOL = 0.005
#: ... within this of its start in x and y (m) ...
DRIFT_TOL = 0.005
#: ... and its up axis within this of vertical (degrees).
TILT_TOL_DEG = 5.0
EXIT_DOES_NOT_STAND = 1


@dataclass
class Standing:
    """How a body stood for :data:`STAND_SECONDS` on one engine (m, degrees)."""

    sim: str
    start_z: float
    end_z: float
    settle: float  # the start clearance: how far it may drop onto the ground
    drift: float
    tilt: float

    @property
    def sank(self) -> float:
        """How far below its expected resting height the root ended (m; < 0: above it)."""
        return (self.start_z - self.settle) - self.end_z

    @property
    def stands(self) -> bool:
        values = (self.end_z, self.drift, self.tilt)
        return (all(math.isfinite(v) for v in values) and abs(self.sank) <= HEIGHT_TOL
                and self.drift <= DRIFT_TOL and self.tilt <= TILT_TOL_DEG)

    def line(self) -> str:
        if not all(math.isfinite(v) for v in (self.end_z, self.drift, self.tilt)):
            return f"{self.sim}: does NOT stand: the physics blew up"
        verdict = "stands" if self.stands else "does NOT stand"
        return (f"{self.sim}: {verdict}: root height {self.start_z:.4f} -> {self.end_z:.4f} m "
                f"({(self.end_z - self.start_z) * 1000:+.1f} mm; the start clearance {self.settle * 1000:.1f} mm), "
                f"drift {self.drift * 1000:.1f} mm, tilt {self.tilt:.1f} deg")


def standing(sim_name: str, sim, body) -> tuple[Standing, object]:
    """Leave ``body`` on zero targets on ``sim`` for one episode (its length: the simulator's
    episode); how it stood, and the trajectory."""
    steps = sim.episode.control_steps
    trajectory = sim.trajectory(body, np.zeros((steps, body.n_controls)))
    root = np.asarray(trajectory.positions[:, 0], dtype=float)
    w, x, y, _ = np.asarray(trajectory.quaternions[-1, 0], dtype=float)
    tilt = math.degrees(math.acos(min(1.0, max(-1.0, 1.0 - 2.0 * (x * x + y * y))))) if np.isfinite(x) else math.nan
    drift = float(np.hypot(*(root[-1, :2] - root[0, :2])))
    settle = max(0.0, lowest_point(body)[0])
    return Standing(sim_name, float(root[0, 2]), float(root[-1, 2]), settle, drift, tilt), trajectory


def describe(name: str, plugin: str, morphology, body) -> list[str]:
    """The body's data, as lines: a summary, its links, its joints, its controls."""
    z, lowest = lowest_point(body)
    growth = body.growth_joints
    quantity = morphology.quantity
    lines = [f"morph={name} (plugin {plugin}) at stage {body.stage:g}: body {body.name}, {len(body.links)} links, "
             f"{len(body.joints)} joints ({body.n_controls} controlled, {len(growth)} growth), total mass "
             f"{body.total_mass:.4f} kg, {quantity.text(morphology.growth_quantity(body.stage))}",
             f"  start: root at z = {body.start_height:.4f} m; lowest point {z * 1000:.1f} mm above the ground "
             f"(link {lowest}); front point {tuple(round(v, 4) for v in body.front)} in the root's frame",
             "  links (name, parent, size x y z m, mass kg):"]
    width = max(len(link.name) for link in body.links)
    for link in body.links:
        size = " ".join(f"{v:.4f}" for v in link.size)
        lines.append(f"    {link.name:<{width}}  {link.parent or '-':<{width}}  {size}  {link.mass:.4f}")
    lines.append("  joints (name, kind, role, axis, range, cap):")
    jw = max((len(j.name) for _, j in body.joints), default=0)
    for _, j in body.joints:
        unit, cap = ("rad", "N m") if j.kind == "revolute" else ("m", "N")
        extra = f", held at {body.setpoint(j):.4f} {unit}" if j.role == "growth" else ""
        lines.append(f"    {j.name:<{jw}}  {j.kind:<9}  {j.role:<7}  {tuple(j.axis)}  [{j.lower:.4g}, {j.upper:.4g}] "
                     f"{unit}  {j.max_effort:g} {cap}{extra}")
    lines.append(f"  controls ({body.n_controls}, the controller's outputs in order): "
                 f"{', '.join(j.name for j in body.controlled) or 'none'}")
    return lines


def _split(items: list[str]) -> tuple[list[float] | None, list[str]]:
    from .replay import _stage_and_overrides

    stage, rest = _stage_and_overrides(items)
    return (None if stage is None else [stage]), rest


def _engines(overrides: list[str], sims: str | None) -> tuple[list[str], bool]:
    """The engines to stand the body on, and whether the command line chose one (``sim=``)."""
    from .plugins import get_registry

    known = get_registry().names("simulator")
    named = [m.group(1) for o in overrides if (m := re.fullmatch(r"\+{0,2}sim=(.+)", o))]
    if sims is not None:
        wanted = [s.strip() for s in sims.split(",") if s.strip()]
        unknown = [s for s in wanted if s not in known]
        if unknown:
            fail(f"--sims {sims}: unknown {', '.join(unknown)}; known: {', '.join(known)}")
        return wanted, bool(named)
    return (named[-1:] if named else list(known)), bool(named)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m morphdev.check", description=__doc__.split("\n\n")[1])
    parser.add_argument("overrides", nargs="*", metavar="overrides",
                        help="config overrides as for python -m morphdev (morph=octopod morph.legs=6 ...); "
                             "stage=<0..1> checks that stage only (default: 0 and 1)")
    parser.add_argument("--sims", metavar="A,B", help="the engines to stand it on (default: every registered one, "
                                                      "or the one sim= names)")
    parser.add_argument("--image", type=Path, metavar="FILE.png",
                        help="the picture of the start pose (default: check-<morph>-stage<stage>.png here)")
    parser.add_argument("--no-image", action="store_true", help="draw no picture")
    parser.add_argument("--seconds", type=float, default=STAND_SECONDS,
                        help=f"how long the body stands on zero targets (default {STAND_SECONDS:g} s)")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if not args.seconds > 0:
        fail(f"--seconds {args.seconds:g}: must be > 0")
    if args.image is not None and args.image.suffix != ".png":
        fail(f"--image {args.image}: give a .png file")
    stages, overrides = _split(args.overrides)
    stages = stages or [0.0, 1.0]
    if args.image is not None and len(stages) > 1:
        fail(f"--image {args.image}: one picture per stage; give stage=<x> with it")
    from .experiment import make_part, plan
    from .replay import compose_config

    base = [o for o in overrides if not o.lstrip("+").startswith("episode.control_steps=")]
    try:
        p = plan(compose_config(base))  # every key checked, the body's start pose too
    except ConfigError as err:
        fail(str(err))
    engines, chosen = _engines(overrides, args.sims)
    engines.sort(key=lambda name: name != p.names["sim"])  # the config's own engine first: it draws the picture
    steps = max(1, round(args.seconds / p.run.episode.control_dt))
    option = _option(base)
    morphology = make_part(p, "morphology", "morph")
    simulators, fallen = {}, []
    try:
        for stage in stages:
            body = morphology.body(stage)
            try:  # plan() checked stages 0 and 1; a stage of the command line's too
                check_body(body, f"morphology {p.names['morph']} at stage {stage:g}")
            except ConfigError as err:
                fail(str(err))
            for line in describe(option or p.names["morph"], p.names["morph"], morphology, body):
                print(line)
            print(f"  standing {steps * p.run.episode.control_dt:g} s on zero targets "
                  f"(height within {HEIGHT_TOL * 1000:g} mm, drift under {DRIFT_TOL * 1000:g} mm, "
                  f"tilt under {TILT_TOL_DEG:g} deg):")
            drawn = None
            for name in engines:
                sim = simulators.get(name)
                if sim is None:
                    sim = simulators[name] = _simulator(name, base, chosen, steps)
                if isinstance(sim, str):
                    print(f"    {name}: cannot run here ({sim})")
                    continue
                result, trajectory = standing(name, sim, body)
                print(f"    {result.line()}")
                if not result.stands:
                    fallen.append(f"{name} at stage {stage:g}")
                drawn = drawn or (name, trajectory)
            if not args.no_image and drawn is not None:
                out = args.image or Path(f"check-{option or body.name}-stage{stage:g}.png")
                _picture(body, drawn, out, steps * p.run.episode.control_dt)
    finally:
        for sim in simulators.values():
            if not isinstance(sim, str):
                sim.close()
    if fallen:
        print(f"morphdev: check: {body.name} does not stand on {', '.join(fallen)}", file=sys.stderr)
        return EXIT_DOES_NOT_STAND
    return 0


def _option(overrides: list[str]) -> str | None:
    named = [m.group(1) for o in overrides if (m := re.fullmatch(r"\+{0,2}morph=(.+)", o))]
    return named[-1] if named else None


def _simulator(name: str, overrides: list[str], chosen: bool, steps: int):
    """Engine ``name`` with an episode of ``steps`` control steps, or why it cannot run here.

    The command line's other ``sim.*`` keys apply only to the engine it chose with ``sim=``."""
    from .experiment import plan
    from .replay import compose_config

    keep = overrides if chosen else [o for o in overrides if not o.lstrip("+").startswith("sim")]
    try:
        p = plan(compose_config([*keep, f"sim={name}", f"episode.control_steps={steps}"]))
        return p.spec().build()
    except (ConfigError, ImportError, OSError, RuntimeError) as err:
        return str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__


def _picture(body, drawn: tuple, out: Path, seconds: float) -> None:
    from .render import draw_trajectory

    name, trajectory = drawn
    done = draw_trajectory(body, trajectory, out, frames=2,
                           title=f"{body.name} at stage {body.stage:g} on {name}: the start pose, and after "
                                 f"{seconds:g} s on zero targets")
    print(f"  picture: {done['path']} (the start pose, and after {seconds:g} s on {name})")


if __name__ == "__main__":
    sys.exit(main())
