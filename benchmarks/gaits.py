"""Likeness to V-REP: the authors' evolved gaits replayed on every engine, as a fraction of
the distance each walked in V-REP, with the diagnostics that say why a replay falls short.

    python -m benchmarks.gaits [--gaits DIR] [--engines ...] [--replays 5] [--preroll N] [--set ENGINE.KEY=VALUE]
                               [--out benchmarks/results.md]

``--gaits`` is a folder of joint-target CSVs (``python -m morphdev.replay --targets`` files:
a header of control names, a row per control step) with a ``vrep_fitness.csv`` beside them
(columns ``file``, ``morph``, ``vrep_head_x_m``: each file's robot and the head's final x it
reached in V-REP); by default ``../shared/gaits`` beside the repository, when present. Each
gait runs on each engine with ``+experiment=paper growth=none morph=<its morph> sim=<engine>``
composed through morphdev's own config, as ``morphdev.replay --targets`` composes and builds
it (the grown body, stage 1; the preset's episode, its 50 ms preroll included), ``--replays``
times, every target plus uniform(-1, +1) mrad
(replay i: ``numpy.random.default_rng(i)``, the same jitter on every engine). Replays are
chaotic: a 1 mrad change can move the end point by a third of the distance, so the table
gives the mean, the sample std and the range, never one replay.

Diagnostics, engine-neutral (mean over the replays unless said), from
``Simulator.trajectory`` (every link's box centre and orientation at the start and after each
control step) and ``Simulator.probe_joint`` (one joint's position and effort every physics
step): the body box's lowest corner, the root's largest tilt, the feet's slip, the servos'
saturation and tracking (one probe run per controlled joint, on replay 0 only) and the growth
joints' sag. An engine that is not registered or whose library does not load is skipped and named.
``--preroll N`` replaces the preset's ``episode.preroll_steps`` (10: the physics steps at zero
targets before the first control step, as the authors' episode starts) by N and writes a
section of its own (``--preroll 0``: the episode of every result committed before the preset
had it). ``--set ENGINE.KEY=VALUE`` (repeatable) overrides one engine's ``sim`` key, e.g.
``--set mujoco.inertia=balanced``: a sensitivity run, which prints its section and writes
nothing (the committed tables are the shipped settings'). Otherwise writes its section into
``results.md`` between the markers below (the rest of the file is left as it is).
"""
from __future__ import annotations

import argparse
import csv
import os
import time
from pathlib import Path

import numpy as np

from .report import write_section

BEGIN, END = "<!-- gaits-benchmark -->", "<!-- /gaits-benchmark -->"
ROOT = Path(__file__).resolve().parents[1]
DEFAULT_GAITS = ROOT.parent / "shared" / "gaits"
ENGINES = ("mujoco", "pybullet", "dart", "ode")
JITTER = 1e-3  # rad: every target + uniform(-JITTER, +JITTER)
CONTACT_MM = 3.0  # a foot's lowest point within this height (mm) of the ground is in contact
SATURATED = 0.99  # |effort| >= 0.99 x the joint's cap counts as saturated
TRACKED = 0.5  # rad/s: the servo tracking diagnostic reads the steps that ask for more than this
OVERRIDES = ("+experiment=paper", "growth=none")
MORPH_ORDER = ("quadruped", "hexapod", "octopod")
TARGET = 0.85  # the likeness asked of every engine: each gait >= 0.85 as far as V-REP did (mean of 5)


def markers(preroll: int | None) -> tuple[str, str]:
    """The section's markers in results.md: one for the preset's episode, one per ``--preroll``."""
    if preroll is None:
        return BEGIN, END
    return f"<!-- gaits-benchmark preroll={preroll} -->", f"<!-- /gaits-benchmark preroll={preroll} -->"


# -- the gaits ------------------------------------------------------------------------------


def read_gaits(folder: Path) -> list[dict]:
    """The gaits of ``folder``: its ``vrep_fitness.csv`` rows (file, morph, vrep_head_x_m)."""
    table = folder / "vrep_fitness.csv"
    if not table.is_file():
        raise SystemExit(f"{folder}: no vrep_fitness.csv (columns file, morph, vrep_head_x_m) beside the gaits")
    with open(table, newline="") as fh:
        rows = list(csv.DictReader(fh))
    gaits = []
    for row in rows:
        try:
            gait = {"file": row["file"].strip(), "morph": row["morph"].strip(), "vrep": float(row["vrep_head_x_m"])}
        except (KeyError, ValueError, AttributeError) as err:
            raise SystemExit(f"{table}: every row needs file, morph and vrep_head_x_m ({err})")
        if not (folder / gait["file"]).is_file():
            raise SystemExit(f"{table}: {gait['file']} is not in {folder}")
        gaits.append(gait)
    if not gaits:
        raise SystemExit(f"{table}: no gaits")
    order = {m: i for i, m in enumerate(MORPH_ORDER)}
    return sorted(gaits, key=lambda g: (order.get(g["morph"], len(order)), g["file"]))


def jittered(targets: np.ndarray, replays: int) -> np.ndarray:
    """[replays, steps, controls]: replay i is ``targets`` + uniform(-1, +1) mrad from seed i."""
    return np.stack([targets + np.random.default_rng(i).uniform(-JITTER, JITTER, targets.shape)
                     for i in range(replays)])


def overrides_for(morph: str, engine: str, preroll: int | None = None, sets: dict | None = None) -> list[str]:
    """The replay's config overrides: ``episode.preroll_steps`` only when it replaces the
    preset's, then the ``sim`` keys ``sets`` gives this engine ({engine: {key: value}})."""
    extra = [f"episode.preroll_steps={preroll}"] if preroll is not None else []
    extra += [f"sim.{k}={v}" for k, v in (sets or {}).get(engine, {}).items()]
    return [*OVERRIDES, f"morph={morph}", f"sim={engine}", *extra]


def build(overrides: list[str], stage: float = 1.0):
    """(plan, body, simulator) as ``morphdev.replay --targets`` composes and builds them."""
    from morphdev.experiment import plan
    from morphdev.plugins import get_registry
    from morphdev.replay import compose_config

    p = plan(compose_config(overrides))
    body = get_registry().entry("morphology", p.names["morph"]).factory(p.configs["morph"]).body(stage)
    return p, body, p.spec().build()


def available(engines, sets: dict | None = None) -> tuple[list[str], dict[str, str]]:
    """The engines that build here (with their ``sets``), and why each other one was skipped."""
    from morphdev.plugins import get_registry

    registered = set(get_registry().names("simulator"))
    ok, skipped = [], {}
    for engine in engines:
        if engine not in registered:
            skipped[engine] = "not a registered simulator"
            continue
        try:
            _, _, sim = build(overrides_for("quadruped", engine, sets=sets))
            sim.close()
            ok.append(engine)
        except Exception as err:  # an engine library that does not load: named, then skipped
            skipped[engine] = f"{type(err).__name__}: {str(err).strip().splitlines()[0] if str(err).strip() else ''}"
    return ok, skipped


# -- diagnostics (engine-neutral, from Trajectory and JointProbe) ---------------------------


def rotations(quats: np.ndarray) -> np.ndarray:
    """Rotation matrices [..., 3, 3] of unit quaternions [..., 4] (w, x, y, z)."""
    q = quats / np.linalg.norm(quats, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def corners(body, traj) -> np.ndarray:
    """World positions of every link's 8 box corners at each sample: [T, L, 8, 3]."""
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    half = np.array([link.size for link in body.links], dtype=float)[:, None, :] / 2 * signs  # [L, 8, 3]
    rot = rotations(traj.quaternions)  # [T, L, 3, 3]
    return traj.positions[:, :, None, :] + np.einsum("tlij,lkj->tlki", rot, half)


def lowest_body_corner(box: np.ndarray) -> float:
    """The root box's lowest corner over the episode (m): a belly that drags comes near 0."""
    return float(np.nanmin(box[:, 0, :, 2]))


def root_height(traj) -> tuple[float, float]:
    """The root's centre height over the episode (m): (mean, lowest); a body that sinks on its
    legs is low throughout, a tilted one only dips a corner."""
    z = traj.positions[:, 0, 2]
    return float(np.nanmean(z)), float(np.nanmin(z))


def lowest_foot(body, box: np.ndarray) -> float:
    """The tibias' lowest corner over the episode (m): below 0 is penetration into the ground."""
    feet = [i for i, link in enumerate(body.links) if link.name.endswith("_tibia")]
    return float(np.nanmin(box[:, feet, :, 2])) if feet else float("nan")


def largest_tilt(traj) -> float:
    """The largest angle (deg) between the root's z axis and world z over the episode."""
    rot = rotations(traj.quaternions[:, 0])
    return float(np.degrees(np.nanmax(np.arccos(np.clip(rot[:, 2, 2], -1.0, 1.0)))))


def feet_slip(body, box: np.ndarray, contact: float = CONTACT_MM / 1000) -> float:
    """Summed over feet (tibias): the horizontal distance a foot's lowest point moves between
    two control-step samples while it is within ``contact`` of the ground at both (m). The
    point is the corner lowest at the first sample, followed to the next."""
    total = 0.0
    for i, link in enumerate(body.links):
        if not link.name.endswith("_tibia"):
            continue
        c = box[:, i]  # [T, 8, 3]
        low = np.nanargmin(np.nan_to_num(c[:-1, :, 2], nan=np.inf), axis=1)  # [T-1]
        t = np.arange(len(low))
        a, b = c[t, low], c[t + 1, low]  # the same corner at t and t + 1
        touching = (a[:, 2] < contact) & (b[:, 2] < contact)
        total += float(np.nansum(np.hypot(b[:, 0] - a[:, 0], b[:, 1] - a[:, 1])[touching]))
    return total


def growth_sag(body, traj) -> tuple[float, float]:
    """Setpoint minus measured extension of every prismatic growth joint (m), from its link's
    box centre relative to its parent's in the parent's frame (the legged family's tibia
    centre sits segment + extension below its femur's): (mean, largest) over joints and samples."""
    index = {link.name: i for i, link in enumerate(body.links)}
    rot = rotations(traj.quaternions)
    sags = []
    for link in body.links:
        j = link.joint
        if j is None or j.role != "growth" or j.kind != "prismatic":
            continue
        parent = body.links[index[link.parent]]
        rel = traj.positions[:, index[link.name]] - traj.positions[:, index[parent.name]]
        local = np.einsum("tji,tj->ti", rot[:, index[parent.name]], rel)  # R^T rel
        zero = np.add(link.origin, link.center) - np.asarray(parent.center)
        measured = (local - zero) @ np.asarray(j.axis, dtype=float)
        sags.append(body.setpoint(j) - measured)
    if not sags:
        return float("nan"), float("nan")
    s = np.asarray(sags)
    return float(np.nanmean(s)), float(np.nanmax(s))


def saturation(sim, body, targets: np.ndarray, episode=None, servo_p: float | None = None) -> tuple[float, float]:
    """(saturation, tracking) of the controlled joints' servos, one ``probe_joint`` run per joint.

    *saturation*: the fraction of physics steps x joints at which |effort| >= 0.99 x the cap.
    *tracking*: on the steps below the cap where the V-REP law asks for more than
    ``TRACKED`` rad/s, the median of the velocity reached over the velocity asked,
    v* = clip(servo_p (target - q) / dt, +-v_max) from the position before the step (1: a
    velocity constraint met in one step, as ODE's motor); NaN without ``episode`` and
    ``servo_p``. Both NaN if the backend reports no efforts.
    """
    hits = steps = 0
    ratios = []
    for a, joint in enumerate(body.controlled):
        try:
            probe = sim.probe_joint(body, joint.name, targets)
        except NotImplementedError:
            return float("nan"), float("nan")
        e = np.abs(np.asarray(probe.efforts, dtype=float))
        hits += int(np.sum(e >= SATURATED * joint.max_effort))
        steps += len(e)
        if episode is not None and servo_p is not None:
            q = np.asarray(probe.positions, dtype=float)
            before = np.r_[0.0, q[:-1]]  # every controlled joint starts at 0
            target = np.r_[np.zeros(episode.preroll_steps), np.repeat(targets[:, a], episode.substeps)][: len(q)]
            asked = np.clip(servo_p * (target - before) / episode.physics_dt, -joint.max_velocity, joint.max_velocity)
            free = (e < SATURATED * joint.max_effort) & (np.abs(asked) > TRACKED)
            ratios.append((q - before)[free] / episode.physics_dt / asked[free])
    tracking = float(np.median(np.concatenate(ratios))) if ratios and sum(map(len, ratios)) else float("nan")
    return (hits / steps if steps else float("nan")), tracking


# -- the measurement ------------------------------------------------------------------------


def measure_one(engine: str, gait: dict, folder: Path, replays: int, preroll: int | None = None,
                sets: dict | None = None) -> dict:
    """Fitness of every replay and the diagnostics of ``gait`` on ``engine``."""
    from morphdev.episode import fitness_from
    from morphdev.replay_targets import read_targets

    t0, c0 = time.perf_counter(), time.process_time()
    p, body, sim = build(overrides_for(gait["morph"], engine, preroll, sets))
    try:
        base = read_targets(folder / gait["file"], [j.name for j in body.controlled])
        steps = p.run.episode.control_steps
        if len(base) != steps:
            raise SystemExit(f"{gait['file']}: {len(base)} rows, the episode has {steps} control steps")
        batch = jittered(base, replays)
        raw = sim.simulate_batch(body, batch)
        fitness, unstable = fitness_from(raw.front_start, raw.front_end, raw.unstable, p.run.episode, body.front_x0)
        diag = {k: [] for k in ("lowest", "centre", "centre_low", "foot", "tilt", "slip", "sag", "sag_max",
                                "traj_diff")}
        for r in range(replays):
            traj = sim.trajectory(body, batch[r])
            box = corners(body, traj)
            diag["lowest"].append(lowest_body_corner(box))
            centre, centre_low = root_height(traj)
            diag["centre"].append(centre)
            diag["centre_low"].append(centre_low)
            diag["foot"].append(lowest_foot(body, box))
            diag["tilt"].append(largest_tilt(traj))
            diag["slip"].append(feet_slip(body, box))
            sag, sag_max = growth_sag(body, traj)
            diag["sag"].append(sag)
            diag["sag_max"].append(sag_max)
            # The trajectory's episode is the scored one: its head's end gives the same fitness.
            head = body.front_x0 + traj.front[-1, 0] - traj.front[0, 0]
            diag["traj_diff"].append(abs(head - fitness[r]))
        sat, tracking = saturation(sim, body, batch[0], p.run.episode, getattr(p.configs["sim"], "servo_p", None))
    finally:
        sim.close()
    f = np.asarray(fitness, dtype=float)
    return {
        "engine": engine, "gait": gait["file"], "morph": gait["morph"], "vrep": gait["vrep"],
        "fitness": f.tolist(), "mean": float(f.mean()), "std": float(f.std(ddof=1)) if len(f) > 1 else 0.0,
        "min": float(f.min()), "max": float(f.max()), "ratio": float(f.mean() / gait["vrep"]),
        "unstable": int(np.sum(unstable)), "start_height": float(body.start_height),
        "preroll": int(p.run.episode.preroll_steps), "inertia": str(getattr(p.configs["sim"], "inertia", "-")),
        **{k: float(np.nanmean(v)) for k, v in diag.items() if k not in ("sag_max", "traj_diff")},
        "sag_max": float(np.nanmax(diag["sag_max"])), "traj_diff": float(np.nanmax(diag["traj_diff"])),
        "saturation": sat, "tracking": tracking, "wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0,
    }


def measure(engines, gaits, folder: Path, replays: int, preroll: int | None = None,
            sets: dict | None = None) -> list[dict]:
    """Every gait on every engine, one row each (printed as it comes)."""
    rows = []
    for engine in engines:
        for gait in gaits:
            row = measure_one(engine, gait, folder, replays, preroll, sets)
            print(f"{engine:8s} {gait['file']:22s} mean {row['mean']:+.3f} m  ratio {row['ratio']:.2f}  "
                  f"std {row['std']:.3f}  ({row['wall_s']:.1f} s)", flush=True)
            rows.append(row)
    return rows


# -- the section of results.md -------------------------------------------------------------


def shown(folder: Path) -> str:
    """The gaits folder as the command gives it: relative to the repository root if it can be."""
    try:
        return os.path.relpath(folder.resolve(), ROOT)
    except ValueError:
        return str(folder)


def likeness_tables(rows: list[dict], engines: list[str], gaits: list[dict]) -> list[str]:
    """Per engine and gait: the replays' head x against V-REP's; then the ratios per engine."""
    lines = ["### Head x as a fraction of V-REP's", "",
             "| engine | gait (robot) | V-REP head x (m) | mean head x (m) | std (m) | min .. max (m) | unstable "
             "| ratio mean / V-REP |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['engine']} | {r['gait']} ({r['morph']}) | {r['vrep']:.3f} | {r['mean']:.3f} | "
                     f"{r['std']:.3f} | {r['min']:.3f} .. {r['max']:.3f} | {r['unstable']} | **{r['ratio']:.2f}** |")
    lines += ["", "| engine | " + " | ".join(g["morph"] for g in gaits) + f" | mean ratio | every gait >= {TARGET} |",
              "|---|" + "---|" * (len(gaits) + 2)]
    for e in engines:
        ratios = [r["ratio"] for r in rows if r["engine"] == e]
        verdict = "yes" if min(ratios) >= TARGET else f"no ({sum(x < TARGET for x in ratios)} below)"
        lines.append(f"| {e} | " + " | ".join(f"{x:.2f}" for x in ratios) + f" | **{np.mean(ratios):.2f}** "
                     f"| {verdict} |")
    return lines + [""]


def diagnostic_table(rows: list[dict]) -> list[str]:
    """Per engine and gait: the diagnostics (means over the replays; saturation of replay 0)."""
    lines = ["### Diagnostics", "",
             "| engine | gait | body's lowest corner (mm) | body centre mean / lowest (mm) | feet's lowest corner (mm) "
             "| largest tilt (deg) | feet's slip (m) | servo saturation (replay 0) | servo tracking (replay 0) "
             "| growth sag mean / max (mm) | s |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        sat = "n/a" if np.isnan(r["saturation"]) else f"{r['saturation']:.1%}"
        track = "n/a" if np.isnan(r["tracking"]) else f"{r['tracking']:.3f}"
        lines.append(f"| {r['engine']} | {r['morph']} | {r['lowest'] * 1000:.1f} | {r['centre'] * 1000:.0f} / "
                     f"{r['centre_low'] * 1000:.0f} | {r['foot'] * 1000:.1f} | "
                     f"{r['tilt']:.1f} | {r['slip']:.3f} | {sat} | {track} | {r['sag'] * 1000:.2f} / {r['sag_max'] * 1000:.2f} "
                     f"| {r['wall_s']:.1f} |")
    return lines + [""]


def render(rows: list[dict], engines, skipped: dict, gaits, folder: Path, replays: int, preroll: int | None,
           load: tuple[str, str], command: str, took: tuple[float, float], sets: dict | None = None) -> str:
    """The section of results.md: the likeness tables, what each diagnostic measures, their table."""
    begin, end = markers(preroll)
    steps = sorted({r["preroll"] for r in rows}) or [preroll]
    n = steps[0] if len(steps) == 1 else "/".join(map(str, steps))
    if preroll is None:
        episode = (f"the preset's episode: `episode.preroll_steps={n}`, {n} physics steps at zero targets before "
                   "the first control step, as the authors' episode starts (`--preroll 0`: without it, in its "
                   "own section)")
    elif preroll:
        episode = f"`episode.preroll_steps={preroll}`: {preroll} physics steps at zero targets before the first control step"
    else:
        episode = ("`episode.preroll_steps=0`: no preroll, the first control step's targets act from the first "
                   "physics step, as every result committed before the preset had the authors' preroll ran")
    label = "" if preroll is None else f", `episode.preroll_steps={preroll}`"
    settings = [f"{e}.{k}={v}" for e, keys in (sets or {}).items() for k, v in keys.items()]
    inertia = sorted({r["inertia"] for r in rows})
    model = (f"; the links' moments `sim.inertia={inertia[0]}` on every engine (the scenes' own, as ODE steps them)"
             if inertia == ["given"] else f"; `sim.inertia` {' / '.join(inertia)}" if inertia else "")
    starts = " / ".join(sorted({f"{r['start_height'] * 1000:.0f}" for r in rows})) or "?"
    lines = [begin, f"## Likeness to V-REP: the authors' evolved gaits on every engine{label}", "",
             f"Command: `{command}` ({len(gaits)} gaits of `{shown(folder)}`, {replays} replays each). Each gait "
             f"runs `{' '.join(OVERRIDES)} morph=<its robot> sim=<engine>` (the grown body) as "
             f"`python -m morphdev.replay --targets` runs it, {episode}{model}. Every target + uniform(-1, +1) mrad, "
             "replay i seeded i (the same jitter on every engine). **Replays are chaotic**: a 1 mrad change of "
             "the targets can move the end point by a third of the distance, so only the mean, the sample std "
             "and the range of the replays are reported, never one replay. Load average before / after: "
             f"{load[0]} / {load[1]}. Took {took[0]:.0f} s wall, {took[1]:.0f} s CPU.", ""]
    if settings:
        lines += ["Sensitivity run, beside the shipped settings: " + ", ".join(f"`{s}`" for s in settings) + ".", ""]
    if skipped:
        lines += ["Skipped: " + "; ".join(f"{e} ({why})" for e, why in skipped.items()) + ".", ""]
    lines += likeness_tables(rows, engines, gaits)
    lines += [
        "Diagnostics, the mean over the replays unless said, from `Simulator.trajectory` (every link's box "
        "centre and orientation at the start and after each of the 30 control steps, i.e. sampled every "
        "100 ms) and `Simulator.probe_joint` (every 5 ms physics step), the same code for every engine:", "",
        "- *body's lowest corner*: the lowest of the body box's 8 corners over the episode: how close the "
        "belly comes to the ground (0 or below: it drags).",
        "- *body centre mean / lowest*: the body box's centre height over the episode, its mean and its lowest "
        f"(it starts at {starts} mm): a body that sinks on its legs is low throughout, a tilted one only dips "
        "a corner.",
        "- *feet's lowest corner*: the lowest corner of any tibia over the episode: below 0 is how far a foot "
        "sinks into the ground (the contact's softness).",
        "- *largest tilt*: the largest angle between the body's z axis and the world's z over the episode.",
        f"- *feet's slip*: summed over the feet, the horizontal distance a tibia's lowest corner moves from one "
        f"control step's sample to the next while it is within {CONTACT_MM:g} mm of the ground at both "
        "(sampled per control step, so slip within a step that comes back is not seen).",
        f"- *servo tracking*: on the physics steps below the cap where the V-REP law asks a controlled joint for "
        f"more than {TRACKED:g} rad/s, the median of the velocity it reached over the velocity asked, "
        "v* = clip(servo_p (target - q) / dt, +-v_max) from its position before the step (`probe_joint`, replay 0): "
        "1 is a velocity constraint met in one step, as ODE's motor meets it.",
        "- *servo saturation*: the fraction of physics steps x controlled joints at which the servo's "
        "|effort| is within 1 % of its cap (`probe_joint`, one run per controlled joint, on replay 0 only).",
        "- *growth sag*: setpoint minus measured extension of the prismatic growth joints, the measured one "
        "from the tibia's box centre relative to its femur's in the femur's frame (0.05 m + extension below "
        "it); mean and largest over legs, samples and replays.",
        "- *s*: wall seconds for the gait on the engine (the replays, their trajectories and the probes).", ""]
    lines += diagnostic_table(rows)
    worst = max((r["traj_diff"] for r in rows), default=0.0)
    lines.append(f"The trajectories are the scored episodes: their head's end gives each replay's fitness within "
                 f"{worst:.1e} m.")
    lines.append(end)
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    """``python -m benchmarks.gaits``: replay, print the tables, write them into results.md."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks.gaits", description=__doc__.splitlines()[0])
    parser.add_argument("--gaits", type=Path, default=DEFAULT_GAITS,
                        help="a folder of target CSVs with vrep_fitness.csv beside them (default ../shared/gaits)")
    parser.add_argument("--engines", nargs="+", default=list(ENGINES), choices=ENGINES)
    parser.add_argument("--replays", type=int, default=5, help="jittered replays per gait and engine (>= 2)")
    parser.add_argument("--preroll", type=int, default=None, metavar="N",
                        help="episode.preroll_steps=N instead of the preset's 10 (physics steps at zero targets "
                             "before the first control step); its own section of results.md")
    parser.add_argument("--set", action="append", default=[], metavar="ENGINE.KEY=VALUE", dest="sets",
                        help="override one engine's sim key (a sensitivity run: prints, writes nothing)")
    parser.add_argument("--out", type=Path, default=Path(__file__).with_name("results.md"))
    args = parser.parse_args(argv)
    if args.replays < 2:
        parser.error("--replays: at least 2 (replays are chaotic; one replay is never reported)")
    if args.preroll is not None and args.preroll < 0:
        parser.error("--preroll: >= 0")
    sets = parse_sets(args.sets, parser)
    gaits = read_gaits(args.gaits)
    before = " ".join(f"{x:.2f}" for x in os.getloadavg())
    t0, c0 = time.perf_counter(), time.process_time()
    engines, skipped = available(args.engines, sets)
    for engine, why in skipped.items():
        print(f"skipped {engine}: {why}")
    rows = measure(engines, gaits, args.gaits, args.replays, args.preroll, sets)
    took = (time.perf_counter() - t0, time.process_time() - c0)
    after = " ".join(f"{x:.2f}" for x in os.getloadavg())
    command = ("python -m benchmarks.gaits"
               + (f" --gaits {shown(args.gaits)}" if args.gaits.resolve() != DEFAULT_GAITS.resolve() else "")
               + (f" --engines {' '.join(args.engines)}" if list(args.engines) != list(ENGINES) else "")
               + (f" --replays {args.replays}" if args.replays != 5 else "")
               + (f" --preroll {args.preroll}" if args.preroll is not None else "")
               + "".join(f" --set {s}" for s in args.sets))
    section = render(rows, engines, skipped, gaits, args.gaits, args.replays, args.preroll, (before, after),
                     command, took, sets)
    print(section)
    if sets:
        print("--set: a sensitivity run, nothing written")
        return
    write_section(args.out, *markers(args.preroll), section)
    print(f"wrote {args.out}")


def parse_sets(items: list[str], parser: argparse.ArgumentParser) -> dict[str, dict[str, str]]:
    """``["mujoco.inertia=balanced", ...]`` as {engine: {key: value}}; a malformed one is a usage error."""
    sets: dict[str, dict[str, str]] = {}
    for item in items:
        target, eq, value = item.partition("=")
        engine, dot, key = target.partition(".")
        if not (eq and dot and key and value) or engine not in ENGINES:
            parser.error(f"--set {item}: expected ENGINE.KEY=VALUE with ENGINE one of {', '.join(ENGINES)}")
        sets.setdefault(engine, {})[key] = value
    return sets


if __name__ == "__main__":
    main()
