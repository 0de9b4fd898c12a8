"""The cross-engine table: the fitness each physics backend gives to the same fixed gaits.

For every gait of :data:`GAITS`, every shipped morphology option (``morph=<option>``, as Hydra
composes it) and the growth stages 1 (full leg length) and 0 (unrolled), each registered
simulator runs one episode of the paper's protocol (``EpisodeConfig()``: 30 control steps
of 100 ms, 5 ms physics) through ``simulate_batch`` with its shipped ``sim`` option,
and the core scores it with ``morphdev.episode.fitness_from`` as ``fitness=forward`` (the
front's forward displacement: a run's default ``head_x`` adds the head's start offset, the
same on every engine). The numbers are the sim-to-sim gap a user inherits by changing
``sim=``: measured, never tuned.

Regenerate (writes the table between the markers of docs/backends.md and the CSV)::

    .venv/bin/python docs/scripts/cross_engine.py

``--engines mujoco,pybullet`` or ``--morphs quadruped`` restrict the run; ``--dry-run``
prints the table without writing; ``--set mujoco.revolute_kp=20`` and
``--morph-set friction=0.7`` change one engine's or every robot's keys for a sensitivity run
(which never writes: the committed table is the shipped configs'), e.g.
``--set mujoco.servo=pd --set pybullet.servo=pd --set dart.servo=pd`` for the earlier servo
laws. Every gait is a deterministic function of the control step and the body's leg layout
(joint names ``leg<pair><l|r>_<swing|lift>`` and their axes), for any number of legs.
"""
from __future__ import annotations

import argparse
import csv
import math
import re
import sys
import time
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path
from typing import Callable, Iterable

import numpy as np
import yaml

from morphdev.body import Body
from morphdev.episode import EpisodeConfig, fitness_from
from morphdev.plugins import get_registry
from morphdev.testing.gaits import backward_sign

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "backends.md"
CSV_PATH = ROOT / "docs" / "results" / "cross_engine.csv"
BEGIN = "<!-- cross-engine:begin -->"
END = "<!-- cross-engine:end -->"

ENGINES = ("mujoco", "pybullet", "dart")
MORPHS = ("quadruped", "hexapod", "octopod")
STAGES = (1.0, 0.0)

# The shared gait law (the trot's, morphdev.testing.gaits): one period of 6 control steps
# (0.6 s), swing amplitude 0.4 rad, lift amplitude 0.5 rad. The gaits differ only in the
# phase of each leg, so a difference between them is the phase pattern's doing. Like the
# swing, the lift is mirrored left/right from the joint's axis (outward_sign): the authors'
# robots have the lift axis -x on every leg, so one positive target would swing the left
# feet inward and the right ones outward, and the robots would turn instead of walking
# ahead (the hexapod's trot on short legs turned by about 90-140 degrees on every engine).
PERIOD = 6.0
SWING = 0.4
LIFT = 0.5

_NAME = re.compile(r"leg(\d+)([lr])_(swing|lift)$")


def leg_layout(body: Body) -> list[tuple[int, int, str]]:
    """(pair, side, kind) of every controlled joint, in controller order.

    ``pair`` counts from the front (0), ``side`` is 0 for left and 1 for right, ``kind``
    "swing" or "lift". Raises ValueError on a joint outside the legged family's naming.
    """
    out = []
    for joint in body.controlled:
        m = _NAME.match(joint.name)
        if m is None:
            raise ValueError(f"cross_engine: joint {joint.name!r} is not a legged-family swing/lift joint")
        out.append((int(m.group(1)), int(m.group(2) == "r"), m.group(3)))
    return out


def outward_sign(axis: tuple, side: str) -> float:
    """+1 if a positive target on this lift joint swings its foot outward (away from the
    body's midline), else -1.

    A foot hanging at z = -L below a lift axis (a_x, 0, 0), turned by theta, moves by
    a_x L sin(theta) along y (left side outward: +y).
    """
    return axis[0] * (1.0 if side == "l" else -1.0)


def phased_gait(body: Body, control_steps: int, phase: Callable[[int, int, int], float]) -> np.ndarray:
    """Targets [control_steps, controls] of the trot's law with leg phases from ``phase``.

    ``phase(pair, side, pairs)`` gives a leg's phase offset (rad); with
    ``phi = 2 pi k / PERIOD + offset`` at control step k, swing ``= SWING cos(phi)`` and lift
    ``= LIFT max(0, sin(phi))``, each signed so that a positive swing moves the foot forward
    (``backward_sign``) and a lift swings it outward (:func:`outward_sign`): the foot is
    raised while it swings forward and pushes backwards on the ground, the same on both sides.
    """
    layout = leg_layout(body)
    pairs = 1 + max(p for p, _, _ in layout)
    k = np.arange(control_steps, dtype=float)
    out = np.zeros((control_steps, len(layout)))
    joints = body.controlled
    for a, (pair, side, kind) in enumerate(layout):
        phi = 2 * np.pi * k / PERIOD + phase(pair, side, pairs)
        lr = "l" if side == 0 else "r"
        if kind == "swing":
            out[:, a] = SWING * np.cos(phi) * backward_sign(joints[a].axis, lr)
        else:
            out[:, a] = LIFT * np.maximum(0.0, np.sin(phi)) * outward_sign(joints[a].axis, lr)
    return out


def gait_trot(body: Body, control_steps: int) -> np.ndarray:
    """Diagonal legs in phase (a tripod on the hexapod): the phases of
    ``morphdev.testing.gaits.trot``, which it equals wherever a positive lift is outward on
    both sides (the compact layout)."""
    return phased_gait(body, control_steps, lambda pair, side, pairs: math.pi * ((pair + side) % 2))


def gait_wave(body: Body, control_steps: int) -> np.ndarray:
    """A metachronal wave running back to front: on each side a leg leads the one in front
    of it by pi / pairs, the right side half a period after the left (the quadruped's
    lateral-sequence walk, the hexapod's ripple); half the legs are lifted at any time, in a
    rolling order instead of the trot's two alternating sets."""
    return phased_gait(body, control_steps, lambda pair, side, pairs: math.pi * side + math.pi * pair / pairs)


def gait_pronk(body: Body, control_steps: int) -> np.ndarray:
    """Every leg in phase: all feet lift and swing forward together, then all push."""
    return phased_gait(body, control_steps, lambda pair, side, pairs: 0.0)


def gait_stand(body: Body, control_steps: int) -> np.ndarray:
    """The baseline: zero targets, the robot stands on straight legs (any motion is drift)."""
    return np.zeros((control_steps, body.n_controls))


#: name -> gait(body, control_steps) -> targets [control_steps, controls] (rad).
GAITS: dict[str, Callable[[Body, int], np.ndarray]] = {
    "trot": gait_trot,
    "wave": gait_wave,
    "pronk": gait_pronk,
    "stand": gait_stand,
}


@dataclass
class Row:
    """One episode of the table: an engine's fitness for a gait, a morphology and a stage."""

    engine: str
    engine_version: str
    morph: str
    legs: int
    stage: float
    extension: float
    gait: str
    fitness: float  # forward displacement of the front (m), as fitness_from scores it
    lateral: float  # sideways displacement of the front (m): heading drift, not scored
    unstable: bool


def morph_configs(names: Iterable[str] = MORPHS) -> dict[str, tuple[str, dict]]:
    """The shipped morphology options as Hydra composes them (schema and option file):
    {option: (registry name, section without ``name``)}."""
    from omegaconf import OmegaConf

    from morphdev.replay import compose_config

    out = {}
    for option in names:
        section = OmegaConf.to_container(compose_config([f"morph={option}"]).morph, resolve=True)
        out[option] = (section.pop("name"), section)
    return out


def build_simulators(names: Iterable[str], episode: EpisodeConfig, log: Callable[[str], None] = print,
                     configs: dict[str, dict] | None = None) -> dict:
    """{name: simulator} for every engine that builds; the others are reported and left out.

    ``configs`` maps an engine to its sim section (default ``{}``: the shipped defaults).
    """
    sims = {}
    for name in names:
        try:
            section = dict((configs or {}).get(name, {}))
            sims[name] = get_registry().build("simulator", name, section, prefix="sim", episode=episode)
        except ImportError as err:  # the engine is not installed: the table omits it
            log(f"skip {name}: engine not importable ({err})")
    return sims


def measure(sims: dict, morphs: dict[str, tuple[str, dict]], stages: Iterable[float] = STAGES,
            gaits: Iterable[str] = tuple(GAITS), episode: EpisodeConfig | None = None,
            log: Callable[[str], None] = print) -> list[Row]:
    """Run every gait on every engine, morphology and stage; one ``simulate_batch`` (all the
    gaits as one batch, one thread) per engine, morphology and stage."""
    episode = episode or EpisodeConfig()
    scoring = replace(episode, fitness="forward")
    gaits = list(gaits)
    rows: list[Row] = []
    for option, (kind_name, section) in morphs.items():
        morph = get_registry().build("morphology", kind_name, dict(section), prefix="morph")
        for stage in stages:
            body = morph.body(stage)
            targets = np.stack([GAITS[g](body, episode.control_steps) for g in gaits])
            for engine, sim in sims.items():
                t0 = time.perf_counter()
                raw = sim.simulate_batch(body, targets, threads=1)
                fit, bad = fitness_from(raw.front_start, raw.front_end, raw.unstable, scoring)
                lateral = np.asarray(raw.front_end, float)[:, 1] - np.asarray(raw.front_start, float)[:, 1]
                version = str(sim.engine_version())
                for i, gait in enumerate(gaits):
                    rows.append(Row(engine, version, option, len(body.controlled) // 2, float(stage),
                                    float(body.extension), gait, float(fit[i]), float(lateral[i]), bool(bad[i])))
                log(f"{engine:>9} {option:>9} stage {stage:g}: "
                    + ", ".join(f"{g} {f:+.3f}" for g, f in zip(gaits, fit))
                    + f"  ({time.perf_counter() - t0:.1f} s)")
    return rows


def tracking_error(sim, body: Body, targets: np.ndarray) -> dict[str, float]:
    """RMS distance (rad) between each controlled joint's position at the end of a control
    step and that step's target, averaged over the swing and over the lift joints: how far
    an engine's servo law lets the legs fall behind the gait (one ``trajectory`` episode)."""
    from morphdev.testing.kinematics import joint_positions

    q = joint_positions(body, sim.trajectory(body, targets))
    err: dict[str, list[float]] = {"swing": [], "lift": []}
    for a, (joint, (_, _, kind)) in enumerate(zip(body.controlled, leg_layout(body))):
        err[kind].append(float(np.sqrt(np.mean((q[joint.name][1:] - targets[:, a]) ** 2))))
    return {kind: float(np.mean(v)) for kind, v in err.items()}


def write_csv(rows: list[Row], path: Path = CSV_PATH) -> None:
    """One line per episode, the columns of :class:`Row` (floats written exactly)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    names = [f.name for f in fields(Row)]
    with path.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=names, lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow(asdict(row))  # floats as repr: read_csv gives the same bits back


def read_csv(path: Path = CSV_PATH) -> list[Row]:
    """The rows :func:`write_csv` wrote."""
    with path.open(newline="") as fh:
        return [Row(r["engine"], r["engine_version"], r["morph"], int(r["legs"]), float(r["stage"]),
                    float(r["extension"]), r["gait"], float(r["fitness"]), float(r["lateral"]),
                    r["unstable"] == "True") for r in csv.DictReader(fh)]


def _version(engine: str, version: str) -> str:
    return version if " " in version else f"{engine} {version}"


def _metres(value: float) -> str:
    return f"{round(value, 4) + 0.0:+.4f}"  # + 0.0: no "-0.0000"


def _relative(spread: float, values: list[float]) -> str:
    median = float(np.median(values))
    return f"{100 * spread / abs(median):.0f} %" if abs(median) >= 0.05 else "-"


def markdown_table(rows: list[Row], episode: EpisodeConfig | None = None) -> str:
    """One line per (morphology, stage, gait), one column of fitness (m) per engine, the
    spread (largest minus smallest) and the spread over the engines' median (only where the
    median is at least 0.05 m). A blown-up episode shows as "unstable"."""
    engines = list(dict.fromkeys(r.engine for r in rows))
    versions = {r.engine: r.engine_version for r in rows}
    cells: dict[tuple, dict[str, Row]] = {}
    for r in rows:
        cells.setdefault((r.morph, r.stage, r.gait), {})[r.engine] = r
    lines = ["| robot | stage (extension) | gait | " + " | ".join(engines) + " | spread | spread / median |",
             "|" + "---|" * (5 + len(engines))]
    for (morph, stage, gait), by_engine in cells.items():
        row = by_engine[next(iter(by_engine))]
        vals = []
        for e in engines:
            r = by_engine.get(e)
            vals.append("n/a" if r is None else "unstable" if r.unstable else _metres(r.fitness))
        good = [r.fitness for r in by_engine.values() if not r.unstable]
        spread, relative = "-", "-"
        if len(good) > 1:
            spread, relative = f"{max(good) - min(good):.4f}", _relative(max(good) - min(good), good)
        lines.append(f"| {morph} | {stage:g} ({row.extension * 1000:.1f} mm) | {gait} | "
                     + " | ".join(vals) + f" | {spread} | {relative} |")
    engines_line = ", ".join(_version(e, versions[e]) for e in engines)
    episode = episode or EpisodeConfig()
    return ("\n".join(lines) + f"\n\nFitness: forward displacement of the front (m) after one episode "
            f"of {episode.control_steps} control steps x {episode.control_dt:g} s, physics "
            f"{episode.physics_dt * 1000:g} ms; engines: {engines_line}.\n")


def replace_between_markers(text: str, content: str, begin: str = BEGIN, end: str = END) -> str:
    """``text`` with everything between the markers replaced by ``content`` (markers kept)."""
    i, j = text.find(begin), text.find(end)
    if i < 0 or j < i:
        raise ValueError(f"cross_engine: markers {begin} ... {end} not found in order")
    return text[: i + len(begin)] + "\n" + content + text[j:]


def write_doc(table: str, path: Path = DOC) -> None:
    path.write_text(replace_between_markers(path.read_text(), table))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--engines", default=",".join(ENGINES), help="comma-separated simulator names")
    ap.add_argument("--morphs", default=",".join(MORPHS), help="morph options")
    ap.add_argument("--gaits", default=",".join(GAITS), help="gaits of GAITS")
    ap.add_argument("--stages", default=",".join(str(s) for s in STAGES), help="growth stages")
    ap.add_argument("--doc", type=Path, default=DOC, help="Markdown file with the markers")
    ap.add_argument("--csv", type=Path, default=CSV_PATH, help="CSV output")
    ap.add_argument("--set", action="append", default=[], metavar="ENGINE.KEY=VALUE",
                    help="override a sim key of one engine (a sensitivity run: writes nothing)")
    ap.add_argument("--morph-set", action="append", default=[], metavar="KEY=VALUE",
                    help="override a morph key of every morphology, e.g. friction=0.7")
    ap.add_argument("--dry-run", action="store_true", help="print the table, write nothing")
    ap.add_argument("--tracking", action="store_true",
                    help="print each engine's servo tracking error per gait instead (writes nothing)")
    args = ap.parse_args(argv)

    sim_configs: dict[str, dict] = {}
    for item in args.set:
        key, _, value = item.partition("=")
        engine, _, field = key.partition(".")
        sim_configs.setdefault(engine, {})[field] = yaml.safe_load(value)
    morphs = morph_configs(args.morphs.split(","))
    for item in args.morph_set:
        key, _, value = item.partition("=")
        for _, section in morphs.values():
            section[key] = yaml.safe_load(value)
    if (args.set or args.morph_set) and not args.dry_run:
        print("--set / --morph-set: a sensitivity run, so nothing is written (as with --dry-run)")
        args.dry_run = True

    episode = EpisodeConfig()
    sims = build_simulators(args.engines.split(","), episode, configs=sim_configs)
    if not sims:
        print("no engine could be built", file=sys.stderr)
        return 1
    if args.tracking:
        for option, (kind_name, section) in morphs.items():
            morph = get_registry().build("morphology", kind_name, dict(section), prefix="morph")
            for stage in [float(x) for x in args.stages.split(",")]:
                body = morph.body(stage)
                for gait in args.gaits.split(","):
                    for engine, sim in sims.items():
                        e = tracking_error(sim, body, GAITS[gait](body, episode.control_steps))
                        print(f"{option:>9} stage {stage:g} {gait:>5} {engine:>9}: RMS tracking error "
                              f"swing {e['swing']:.3f} rad, lift {e['lift']:.3f} rad")
        for sim in sims.values():
            sim.close()
        return 0
    try:
        rows = measure(sims, morphs,
                       [float(s) for s in args.stages.split(",")], args.gaits.split(","), episode)
    finally:
        for sim in sims.values():
            sim.close()
    table = markdown_table(rows, episode)
    print(table)
    if not args.dry_run:
        write_csv(rows, args.csv)
        write_doc(table, args.doc)
        print(f"wrote {args.csv} and the table in {args.doc}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
