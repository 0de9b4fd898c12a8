"""The backend conformance checks: plain functions taking a registered simulator's name.

Each check builds the backend from the registry (``get_registry().build("simulator", name,
config)``), runs real simulations of the paper's legged robots and raises
:class:`ConformanceError` (an AssertionError) with the measured numbers when the backend
misbehaves, or :class:`SkipCheck` when the backend cannot run the check (its engine does not
import, it is not implemented yet, or it lacks an optional method such as
:meth:`~morphdev.simulator.Simulator.probe_joint`). On success a check returns its
measurements as a dict (handy for reports).

Use them from any test runner::

    from morphdev.testing import conformance
    conformance.check_standing_height("mybackend", config={"solver": "fast"})

or subclass :class:`morphdev.testing.suite.ConformanceSuite` in a pytest module.
Nothing here imports an engine or pytest.
"""
from __future__ import annotations

import contextlib
import math
from dataclasses import replace
from typing import Any, Callable, Iterator

import numpy as np

from morphdev.body import Body, Joint, Link
from morphdev.development import plan_from_stages, ramp
from morphdev.episode import EpisodeConfig, fitness_from
from morphdev.plugins import get_registry
from morphdev.simulator import GrowthPlan, Simulator

from .gaits import trot
from .kinematics import joint_positions, link_origins

# Tolerances, in one place so that a backend author sees what is asserted.
MASS_RTOL = 0.01  # total mass within 1 % of the description
HEIGHT_TOL = 0.005  # standing body height within 5 mm of the geometry's prediction (m)
# A revolute joint driven beyond its range may overshoot the limit by RANGE_TOL_PEAK at an
# impact (soft limit constraints: MuJoCo ~2.5, pybullet ~2.0 deg here) and by RANGE_TOL_HELD
# once it rests against the limit (the last 0.2 s of each half of the test).
RANGE_TOL_PEAK = math.radians(3.0)
RANGE_TOL_HELD = math.radians(0.5)
STEP_ANGLE = math.radians(45.0)  # the step-response test's target
STEP_FRACTION = 0.9  # ... of which must be reached
STEP_TIME = 0.25  # ... within this time (s)
EFFORT_RTOL = 1e-6  # reported servo effort may exceed the cap by this fraction (rounding)
LIMIT_TOL = 1e-6  # a joint this close to a position limit (rad or m) rests on its stop
EXTENSION_TOL = 0.005  # a growth joint holds its extension within 5 mm under load (m)
FORWARD_MIN = 0.1  # the fixed trot moves the front at least this far in one episode (m)
# Fine episodes for timing checks: a control step of 10 ms gives trajectory samples every 10 ms.
FINE_DT = 0.01
# The authors' V-REP servo (docs/paper.md, "The joints' controller"): each physics
# step v = clip(P e / dt, +-v_max), reached with at most the joint's max effort. The checks
# use the backend's ``config.servo_p`` when it has one, else this.
SERVO_P = 0.1
SERVO_STEP = {"revolute": 1.5, "prismatic": 2.0}  # step targets (rad, m): >= 4x the linear range
SLEW_VEL_RTOL = 0.02  # slewing: every velocity within 2 % of v_max; never above v_max by more
SLEW_MIN_SAMPLES = 10  # ... over at least this many physics steps
RATE_RTOL = 0.10  # the approach's fitted exponential rate within 10 % of P / dt
FIT_LOG_TOL = 0.10  # ... and every point of the fit within 0.1 of ln(error) (10 %)
FIT_FLOOR = 1e-3  # the approach is fitted while the error is 1e-3 .. 0.8 of v_max dt / P
SAG_REVOLUTE_TOL = 0.003  # standing on zero targets for 3 s: revolute joints within 3 mrad
SAG_PRISMATIC_TOL = 0.00025  # ... and growth joints within 0.25 mm of the extension (m)
RAMP_TOL = 0.003  # a growth joint follows its plan's ramp within 3 mm (or the backend's growth_ramp_tol)
PLAN_START_TOL = 1e-6  # ... and starts where the plan says, root and growth joints (m)


class ConformanceError(AssertionError):
    """A backend failed a conformance check; the message holds the measurements."""


class SkipCheck(Exception):
    """The backend cannot run this check (engine missing, not implemented, optional method)."""


@contextlib.contextmanager
def _skips(name: str) -> Iterator[None]:
    """Turn 'cannot run' into SkipCheck; let real failures through."""
    try:
        yield
    except NotImplementedError as err:
        raise SkipCheck(f"{name}: not implemented: {err}") from err
    except ImportError as err:
        raise SkipCheck(f"{name}: engine not importable: {err}") from err


def make_simulator(name: str, config: dict | None = None, episode: EpisodeConfig | None = None) -> Simulator:
    """Build the registered simulator ``name`` (SkipCheck if it cannot be built)."""
    with _skips(name):
        return get_registry().build("simulator", name, dict(config or {}), prefix="sim",
                                    episode=episode or EpisodeConfig())


def legged_body(legs: int = 4, stage: float = 0.0) -> tuple[Any, Body]:
    """The paper's legged morphology with ``legs`` legs and its body at ``stage``."""
    morph = get_registry().build("morphology", "legged", {"legs": legs}, prefix="morph")
    return morph, morph.body(stage)


def _steps(duration: float, dt: float) -> int:
    return int(round(duration / dt))


def _fine_episode(base: EpisodeConfig, duration: float) -> EpisodeConfig:
    return replace(base, control_dt=FINE_DT, control_steps=_steps(duration, FINE_DT))


def _fail(ok: bool, message: str) -> None:
    if not ok:
        raise ConformanceError(message)


def _closing(sim: Simulator):
    return contextlib.closing(sim)


# -- the checks --------------------------------------------------------------------------------
def check_total_mass(name: str, config: dict | None = None) -> dict:
    """The compiled model's total mass is within 1 % of the description (quadruped, octopod)."""
    out = {}
    with _skips(name), _closing(make_simulator(name, config)) as sim:
        for legs in (4, 8):
            for stage in (0.0, 1.0):
                _, body = legged_body(legs, stage)
                mass = float(sim.model_mass(body))
                out[f"legs{legs}_stage{stage}"] = mass
                _fail(abs(mass - body.total_mass) <= MASS_RTOL * body.total_mass,
                      f"{name}: {legs} legs, stage {stage}: model mass {mass:.4f} kg, "
                      f"description {body.total_mass:.4f} kg (tolerance 1 %)")
    return out


def _hold_still(name: str, config: dict | None, legs: int, stage: float, duration: float = 1.0):
    """Zero targets for ``duration`` s: (morphology, body, trajectory)."""
    ep = EpisodeConfig()
    ep = replace(ep, control_steps=_steps(duration, ep.control_dt))
    morph, body = legged_body(legs, stage)
    with _closing(make_simulator(name, config, ep)) as sim:
        traj = sim.trajectory(body, np.zeros((ep.control_steps, body.n_controls)))
    return morph, body, traj


def check_standing_height(name: str, config: dict | None = None, legs: int = 4) -> dict:
    """Zero targets: after 1 s the body centre is within 5 mm of the geometry's prediction,
    at extension 0 and at the full stroke (0.075 m)."""
    out = {}
    with _skips(name):
        for stage in (0.0, 1.0):
            morph, body, traj = _hold_still(name, config, legs, stage)
            z = float(traj.positions[-1, 0, 2])
            want = morph.standing_height(stage)
            out[f"extension_{body.extension:.3f}"] = z
            _fail(math.isfinite(z) and abs(z - want) <= HEIGHT_TOL,
                  f"{name}: extension {body.extension:.3f} m: body height after 1 s {z:.4f} m, "
                  f"geometry predicts {want:.4f} m (tolerance {HEIGHT_TOL * 1000:.0f} mm)")
    return out


def check_prismatic_holds(name: str, config: dict | None = None, legs: int = 4) -> dict:
    """Zero targets for 1 s: every growth joint stays within 5 mm of ``body.extension``
    under the robot's weight (at half and full stroke: half stroke is away from the limits)."""
    out = {}
    with _skips(name):
        for stage in (0.5, 1.0):
            _, body, traj = _hold_still(name, config, legs, stage)
            q = joint_positions(body, traj)
            worst = max(float(np.max(np.abs(q[j.name][1:] - body.extension))) for j in body.growth_joints)
            out[f"extension_{body.extension:.4f}"] = worst
            _fail(worst <= EXTENSION_TOL,
                  f"{name}: growth joints at {body.extension:.4f} m drift by up to {worst * 1000:.2f} mm "
                  f"under load (tolerance {EXTENSION_TOL * 1000:.0f} mm)")
    return out


def check_joint_ranges(name: str, config: dict | None = None, legs: int = 4) -> dict:
    """Targets beyond the range (1.5x the limit, first up then down, the robot's weight pushing
    the lift joints) leave every revolute joint within its range: + 3 degrees at the impacts,
    + 0.5 degrees once resting against the limit."""
    with _skips(name):
        _, body = legged_body(legs, 1.0)
        ep = _fine_episode(EpisodeConfig(), 1.0)
        lo, hi = body.control_ranges()
        half = ep.control_steps // 2
        targets = np.concatenate([np.tile(1.5 * hi, (half, 1)), np.tile(1.5 * lo, (ep.control_steps - half, 1))])
        with _closing(make_simulator(name, config, ep)) as sim:
            traj = sim.trajectory(body, targets)
        q = joint_positions(body, traj)
        _fail(all(np.all(np.isfinite(v)) for v in q.values()), f"{name}: non-finite joint positions")
        # Samples at rest against the limits: the last 0.2 s of each half (trajectory index
        # t is after control step t; index 0 is the start pose).
        rest = _steps(0.2, FINE_DT)
        held = np.r_[half - rest + 1:half + 1, ep.control_steps - rest + 1:ep.control_steps + 1]
        peak, still = {}, {}
        for j in body.controlled:
            out_of = np.maximum(np.maximum(q[j.name] - j.upper, j.lower - q[j.name]), 0.0)
            peak[j.name], still[j.name] = float(np.max(out_of)), float(np.max(out_of[held]))
        for label, over, tol in (("at an impact", peak, RANGE_TOL_PEAK), ("held against the limit", still, RANGE_TOL_HELD)):
            worst = max(over, key=over.get)
            _fail(over[worst] <= tol,
                  f"{name}: joint {worst} leaves its range by {math.degrees(over[worst]):.2f} deg {label} "
                  f"(tolerance {math.degrees(tol):.1f} deg)")
    return {"peak_overshoot_deg": math.degrees(max(peak.values())),
            "held_overshoot_deg": math.degrees(max(still.values()))}


def _step_targets(body: Body, steps: int, joints: tuple[str, ...]) -> np.ndarray:
    names = [j.name for j in body.controlled]
    targets = np.zeros((steps, body.n_controls))
    for j in joints:
        targets[:, names.index(j)] = STEP_ANGLE
    return targets


STEP_JOINTS = ("leg0l_swing", "leg0l_lift")


def check_step_response(name: str, config: dict | None = None, legs: int = 4) -> dict:
    """The standing robot's front-left swing and lift joints, stepped to 45 degrees, reach
    90 % of it within 0.25 s (joint angles read from the trajectory every 10 ms)."""
    with _skips(name):
        _, body = legged_body(legs, 0.0)
        ep = _fine_episode(EpisodeConfig(), 0.5)
        with _closing(make_simulator(name, config, ep)) as sim:
            traj = sim.trajectory(body, _step_targets(body, ep.control_steps, STEP_JOINTS))
        q = joint_positions(body, traj)
        out = {}
        for j in STEP_JOINTS:
            reached = np.nonzero(q[j] >= STEP_FRACTION * STEP_ANGLE)[0]
            t = float(traj.times[reached[0]]) if reached.size else math.inf
            out[j] = t
            _fail(t <= STEP_TIME + 1e-9,
                  f"{name}: {j} reaches {STEP_FRACTION:.0%} of a 45 deg step after {t:.3f} s "
                  f"(must be <= {STEP_TIME} s; reached {math.degrees(np.max(q[j])):.1f} deg)")
    return out


def _servo_efforts(joint, probe) -> np.ndarray:
    """The probe's efforts without a stop's reaction: where the joint sits on a position limit
    (within 1e-6) and the effort pushes it away from that limit, the stop may be doing the
    pushing, and DART reports its reaction as the joint's constraint force."""
    q, f = np.asarray(probe.positions, dtype=float), np.asarray(probe.efforts, dtype=float)
    stop = ((q >= joint.upper - LIMIT_TOL) & (f < 0)) | ((q <= joint.lower + LIMIT_TOL) & (f > 0))
    return f[~stop]


def check_effort_caps(name: str, config: dict | None = None, legs: int = 4) -> dict:
    """The servo effort never exceeds the joint's ``max_effort``: the 45-degree step, targets
    beyond the range, and the growth joint at full stroke under load (needs ``probe_joint``).
    A step where the joint rests on a position limit and the effort pushes it off the limit
    is left out: that force may be the stop's (see :func:`_servo_efforts`)."""
    out = {}
    with _skips(name):
        _, body = legged_body(legs, 1.0)
        ep = replace(EpisodeConfig(), control_steps=5)
        lo, hi = body.control_ranges()
        cases = [
            ("leg0l_swing", _step_targets(body, 5, STEP_JOINTS)),
            ("leg0l_lift", _step_targets(body, 5, STEP_JOINTS)),
            ("leg0l_lift", np.tile(1.5 * hi, (5, 1))),
            ("leg0l_extend", np.zeros((5, body.n_controls))),
        ]
        joints = {j.name: j for _, j in body.joints}
        caps = {j.name: j.max_effort for _, j in body.joints}
        with _closing(make_simulator(name, config, ep)) as sim:
            for joint, targets in cases:
                probe = sim.probe_joint(body, joint, targets)
                _fail(np.all(np.isfinite(probe.efforts)), f"{name}: {joint}: non-finite efforts")
                servo = _servo_efforts(joints[joint], probe)
                _fail(servo.size >= len(probe.efforts) // 5,
                      f"{name}: {joint}: only {servo.size} of {len(probe.efforts)} steps off the position limits")
                peak = float(np.max(np.abs(servo)))
                out[joint] = max(out.get(joint, 0.0), peak)
                _fail(peak <= caps[joint] * (1 + EFFORT_RTOL),
                      f"{name}: {joint} applied {peak:.4f}, above its cap {caps[joint]}")
    return out


def _random_targets(body: Body, episodes: int, steps: int, seed: int) -> np.ndarray:
    lo, hi = body.control_ranges()
    return np.random.default_rng(seed).uniform(lo, hi, (episodes, steps, body.n_controls))


def _fitness(sim: Simulator, body: Body, targets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    raw = sim.simulate_batch(body, targets)
    fit, bad = fitness_from(raw.front_start, raw.front_end, raw.unstable, sim.episode)
    return fit, bad


def _same(a: np.ndarray, b: np.ndarray, declared) -> tuple[bool, float]:
    diff = float(np.max(np.abs(a - b))) if a.size else 0.0
    if declared == "bitwise":
        return bool(np.array_equal(a, b)), diff
    return diff <= float(declared), diff


def check_determinism(name: str, config: dict | None = None, legs: int = 4) -> dict:
    """The same controls give the same fitness: twice in one batch, again after another body
    ran, and on a second simulator instance; bitwise or within the backend's declared
    tolerance (``Simulator.deterministic``)."""
    with _skips(name):
        _, body = legged_body(legs, 0.5)
        _, other = legged_body(legs, 1.0)
        targets = _random_targets(body, 2, EpisodeConfig().control_steps, seed=7)
        batch = np.concatenate([targets, targets])
        with _closing(make_simulator(name, config)) as sim:
            declared = getattr(sim, "deterministic", 1e-9)
            first, _ = _fitness(sim, body, batch)
            sim.simulate_batch(other, targets[:1])
            again, _ = _fitness(sim, body, targets)
        with _closing(make_simulator(name, config)) as fresh:
            third, _ = _fitness(fresh, body, targets)
        out = {"declared": declared}
        for label, a, b in (("in one batch", first[:2], first[2:]), ("after another body", first[:2], again),
                            ("on a new instance", first[:2], third)):
            ok, diff = _same(a, b, declared)
            out[label] = diff
            _fail(ok, f"{name}: same controls {label}: fitness differs by {diff:.3g} "
                      f"(declared determinism: {declared})")
    return out


def check_random_controls(
    name: str, config: dict | None = None, legs: int = 4, episodes: int = 100, duration: float = 1.5
) -> dict:
    """Random targets (uniform in range, new each control step) over ``episodes`` episodes of
    ``duration`` s (half the paper's, to keep the suite fast), half at extension 0 and half
    fully grown: no NaN fitness, no blow-up."""
    ep = EpisodeConfig()
    ep = replace(ep, control_steps=_steps(duration, ep.control_dt))
    with _skips(name), _closing(make_simulator(name, config, ep)) as sim:
        steps = sim.episode.control_steps
        bad_total, fits = 0, []
        for stage, n, seed in ((0.0, episodes // 2, 1), (1.0, episodes - episodes // 2, 2)):
            _, body = legged_body(legs, stage)
            raw = sim.simulate_batch(body, _random_targets(body, n, steps, seed))
            # fitness_from replaces non-finite values, so the backend's own output is checked:
            # a front point it could not compute must come with the unstable flag.
            hidden = _unflagged_nonfinite(raw)
            _fail(not hidden.any(), f"{name}: {int(hidden.sum())} of {n} random-control episodes at stage {stage} "
                                    "returned a non-finite front point without flagging it unstable")
            fit, bad = fitness_from(raw.front_start, raw.front_end, raw.unstable, sim.episode)
            bad_total += int(np.sum(bad))
            fits.append(fit)
        _fail(bad_total == 0, f"{name}: {bad_total} of {episodes} random-control episodes blew up")
        allfit = np.concatenate(fits)
    return {"episodes": episodes, "min": float(allfit.min()), "max": float(allfit.max())}


def check_forward_gait(name: str, config: dict | None = None, legs: int = 4) -> dict:
    """The fixed trot (:func:`morphdev.testing.gaits.trot`) moves the robot forward at least
    0.1 m in one episode, unrolled and grown; the same trot reversed moves it backward."""
    out = {}
    with _skips(name), _closing(make_simulator(name, config)) as sim:
        steps = sim.episode.control_steps
        for stage in (0.0, 1.0):
            _, body = legged_body(legs, stage)
            targets = np.stack([trot(body, steps), trot(body, steps, direction=-1.0)])
            fit, bad = _fitness(sim, body, targets)
            out[f"stage{stage}"] = (float(fit[0]), float(fit[1]))
            _fail(not bad.any(), f"{name}: the trot blew up at stage {stage}")
            _fail(fit[0] >= FORWARD_MIN, f"{name}: the forward trot moved {fit[0]:+.3f} m at stage {stage} "
                                         f"(must be >= {FORWARD_MIN} m)")
            _fail(fit[1] <= -FORWARD_MIN, f"{name}: the reversed trot moved {fit[1]:+.3f} m at stage {stage} "
                                          f"(must be <= -{FORWARD_MIN} m)")
    return out


def _unflagged_nonfinite(raw) -> np.ndarray:
    """Episodes [P] whose raw front point (start or end) is not finite but not flagged unstable."""
    finite = np.all(np.isfinite(raw.front_start), axis=1) & np.all(np.isfinite(raw.front_end), axis=1)
    return ~finite & ~np.asarray(raw.unstable, dtype=bool)


def check_blowup_flagged(name: str, config: dict | None = None, legs: int = 4) -> dict:
    """Non-finite targets never raise: the backend flags the episode unstable or, if it
    ignores the non-finite targets, returns a finite front point (never a NaN that only the
    core's fitness would catch); the next episode is unaffected (the same fitness as
    before, per the declared determinism)."""
    with _skips(name), _closing(make_simulator(name, config)) as sim:
        _, body = legged_body(legs, 0.5)
        steps = sim.episode.control_steps
        good = _random_targets(body, 1, steps, seed=3)
        poison = good.copy()
        poison[0, steps // 2] = np.nan
        before, _ = _fitness(sim, body, good)
        try:
            raw = sim.simulate_batch(body, poison)
        except Exception as err:  # the contract: never raise on a blow-up
            raise ConformanceError(f"{name}: NaN targets raised {type(err).__name__}: {err}") from err
        _fail(np.shape(raw.front_end) == (1, 3) and np.shape(raw.unstable) == (1,),
              f"{name}: one row of targets must give one episode")
        _fail(not _unflagged_nonfinite(raw)[0],
              f"{name}: NaN targets gave a non-finite front point {raw.front_end[0]} without the unstable flag")
        flagged = bool(raw.unstable[0])
        after, _ = _fitness(sim, body, good)
        ok, diff = _same(before, after, getattr(sim, "deterministic", 1e-9))
        _fail(ok, f"{name}: an episode after a blow-up differs by {diff:.3g} from before it")
    return {"flagged": flagged}


def check_policy_matches_batch(name: str, config: dict | None = None, legs: int = 4) -> dict:
    """``simulate_policy`` with a policy replaying the trot gives ``simulate_batch``'s result."""
    with _skips(name), _closing(make_simulator(name, config)) as sim:
        _, body = legged_body(legs, 0.0)
        targets = trot(body, sim.episode.control_steps)
        batch, _ = _fitness(sim, body, targets[None])
        raw = sim.simulate_policy(body, lambda k, obs: targets[k])
        _fail(np.shape(raw.front_end) == (1, 3), f"{name}: simulate_policy must return one episode")
        policy, _ = fitness_from(raw.front_start, raw.front_end, raw.unstable, sim.episode)
        ok, diff = _same(batch, policy, getattr(sim, "deterministic", 1e-9))
        _fail(ok, f"{name}: simulate_policy differs from simulate_batch by {diff:.3g}")
    return {"fitness": float(batch[0])}


def check_root_path(name: str, config: dict | None = None, legs: int = 4) -> dict:
    """A backend that declares ``reports_root_path`` reports, when ``episode.fall`` asks for it,
    the root link's frame at the start and after every control step (``BatchResult.root_path``):
    the start pose first, unit quaternions, the front point on its last entry the batch's
    ``front_end``, the same path from ``simulate_policy``; and none when no fall is asked for."""
    from morphdev.episode import front_on_path

    registry = get_registry()
    with _skips(name):
        if not getattr(registry.entry("simulator", name).factory, "reports_root_path", False):
            raise SkipCheck(f"{name} does not declare reports_root_path (episode.fall is refused on it)")
        episode = replace(EpisodeConfig(), fall="end")
        with _closing(make_simulator(name, config, episode)) as sim:
            _, body = legged_body(legs, 0.0)
            targets = trot(body, sim.episode.control_steps)
            raw = sim.simulate_batch(body, np.stack([targets, np.zeros_like(targets)]))
            k = sim.episode.control_steps
            _fail(raw.root_path is not None and np.shape(raw.root_path) == (2, k + 1, 7),
                  f"{name}: root_path is {None if raw.root_path is None else np.shape(raw.root_path)}, "
                  f"not [2, {k + 1}, 7]")
            start = np.array([0.0, 0.0, body.start_height, 1.0, 0.0, 0.0, 0.0])
            first = float(np.abs(raw.root_path[:, 0] - start).max())
            _fail(first <= PLAN_START_TOL, f"{name}: the root path starts {first:.3g} from the start pose {start}")
            norm = float(np.abs(np.linalg.norm(raw.root_path[..., 3:], axis=-1) - 1.0).max())
            _fail(norm <= 1e-6, f"{name}: the root path's quaternions are {norm:.3g} from unit length")
            front = float(np.abs(front_on_path(raw.root_path[:, -1], body) - raw.front_end).max())
            _fail(front <= 1e-6, f"{name}: the front point on the root path's last entry is {front:.3g} m from "
                                 "front_end: the path is not the root link's frame")
            policy = sim.simulate_policy(body, lambda step, obs: targets[step])
            ok, diff = _same(raw.root_path[:1], policy.root_path, getattr(sim, "deterministic", 1e-9))
            _fail(ok, f"{name}: simulate_policy's root path differs from simulate_batch's by {diff:.3g}")
        with _closing(make_simulator(name, config)) as sim:
            plain = sim.simulate_batch(body, targets[None])
            _fail(plain.root_path is None, f"{name}: a root path without episode.fall (it costs every batch)")
    return {"start_error": first, "front_error": front}


# -- the V-REP servo law ----------------------------------------------------------------------
def _vrep_simulator(
    name: str, config: dict | None, episode: EpisodeConfig, any_servo: bool
) -> tuple[Simulator, float]:
    """The backend built with ``config`` and the P of the law to check; SkipCheck unless it
    runs the V-REP servo (a ``servo`` config key set to ``"vrep"``) or ``any_servo``."""
    sim = make_simulator(name, config, episode)
    servo = getattr(sim.config, "servo", None)
    if servo != "vrep" and not any_servo:
        sim.close()
        why = "has no servo=vrep setting" if servo is None else f"runs servo={servo!r}"
        raise SkipCheck(f"{name}: {why}, the V-REP servo law is not checked")
    return sim, float(getattr(sim.config, "servo_p", SERVO_P))


def servo_rig(kind: str = "revolute") -> Body:
    """A one-joint body for the servo step response: a 20 kg slab (0.4 x 0.4 x 0.04 m) lying
    on the ground, and on its +y edge a box of the authors' segment size (0.02 x 0.05 x
    0.005 m, solid box inertia, so that every engine compiles the same rig) on the joint under
    test, clear of the ground.

    ``revolute``: the authors' coxa (0.25 kg, centre 0.0365 m out) on a swing joint (axis z,
    so gravity exerts no torque), 2.5 N m, 2 pi rad/s, range +-pi. ``prismatic``: a 0.1 kg
    box on a horizontal slide along +y, 50 N, 10 m/s, range +-3 m. The joint's role is
    ``control``, so its target is the controller's output.
    """
    slab = Link("slab", None, (0.0, 0.0, 0.0), (0.4, 0.4, 0.04), (0.0, 0.0, 0.0), 20.0)
    if kind == "revolute":
        joint = Joint("servo", "revolute", (0.0, 0.0, 1.0), -math.pi, math.pi, 2.5, max_velocity=2 * math.pi)
        center = (0.0, 0.0365, 0.0)  # the coxa's centre, outward of its swing axis
        mass = 0.25
    elif kind == "prismatic":
        joint = Joint("servo", "prismatic", (0.0, 1.0, 0.0), -3.0, 3.0, 50.0, max_velocity=10.0)
        center = (0.0, 0.025, 0.0)
        # Lighter than a segment: braking from 10 m/s as the law asks (1 m/s less each step)
        # takes 20 N here, but exactly the 50 N cap with 0.25 kg.
        mass = 0.1
    else:
        raise ValueError(f"kind={kind!r}: revolute or prismatic")
    arm = Link("arm", "slab", (0.0, 0.2, 0.0), (0.02, 0.05, 0.005), center, mass, joint)
    return Body("servo_rig", (slab, arm), start_height=0.02, extension=0.0, front=(0.2, 0.0, 0.0))


def check_servo_step(
    name: str, config: dict | None = None, kind: str = "revolute", any_servo: bool = False
) -> dict:
    """The V-REP servo's step response on :func:`servo_rig` (one joint swinging freely, 1 s,
    ``probe_joint`` every physics step), target 1.5 rad (revolute) or 2 m (prismatic):

    - slew: while the error before a step is above the law's linear range v_max dt / P and
      the effort is below 99 % of the cap, the measured velocity (position difference over
      dt) is within 2 % of v_max (2 pi rad/s, 10 m/s; or the backend's declared
      ``servo_slew_rtol``), on at least 10 steps, not counting the step right after one at
      the cap; it never exceeds v_max by more than 2 %;
    - approach: a straight-line fit of ln(error) against time, over the steps whose error is
      1e-3 .. 0.8 of the linear range, has a rate within 10 % of P / dt (20 /s), and every
      point within 0.1 of the fit. (The law applied per step shrinks the error by 1 - P a
      step: rate -ln(1 - P) / dt = 21.07 /s, which the tolerance includes.)
    - the effort never exceeds the joint's cap (relative 1e-6).

    Skipped unless the backend's config has ``servo="vrep"``; ``any_servo=True`` holds
    whatever servo the backend runs to the law (to measure how far another servo is from it).
    """
    with _skips(name):
        body = servo_rig(kind)
        joint = body.links[1].joint
        target = SERVO_STEP[kind]
        ep = replace(EpisodeConfig(), control_steps=_steps(1.0, EpisodeConfig().control_dt))
        sim, P = _vrep_simulator(name, config, ep, any_servo)
        with _closing(sim):
            probe = sim.probe_joint(body, joint.name, np.full((ep.control_steps, 1), target))
        dt, vmax, cap = ep.physics_dt, joint.max_velocity, joint.max_effort
        q = np.asarray(probe.positions, dtype=float)
        effort = np.abs(np.asarray(probe.efforts, dtype=float))
        _fail(bool(np.all(np.isfinite(q)) and np.all(np.isfinite(effort))), f"{name}: {kind} servo: non-finite record")
        before = np.r_[0.0, q[:-1]]  # the position each step started from
        velocity = (q - before) / dt
        linear = vmax * dt / P  # below this error the law is not clipped
        # A step right after one at the effort cap hands over from torque-limited to
        # velocity-limited motion: a constraint solver meets v_max at once, an implicitly
        # integrated motor (MuJoCo) closes part of the gap; neither counts as slewing.
        below = effort < 0.99 * cap
        slewing = (target - before > linear) & below & np.r_[False, below[:-1]]
        n_slew = int(np.sum(slewing))
        _fail(n_slew >= SLEW_MIN_SAMPLES,
              f"{name}: {kind} servo: only {n_slew} steps slew below the effort cap (need {SLEW_MIN_SAMPLES}; "
              f"peak velocity {velocity.max():.4g}, v_max {vmax:.4g})")
        slew_dev = float(np.max(np.abs(velocity[slewing] / vmax - 1.0)))
        rtol = max(SLEW_VEL_RTOL, float(getattr(sim, "servo_slew_rtol", SLEW_VEL_RTOL)))
        _fail(slew_dev <= rtol,
              f"{name}: {kind} servo slews at {velocity[slewing].min():.4g} .. {velocity[slewing].max():.4g}, "
              f"v_max {vmax:.4g} (tolerance {rtol:.0%})")
        peak_v = float(velocity.max())
        _fail(peak_v <= vmax * (1 + SLEW_VEL_RTOL),
              f"{name}: {kind} servo moves at {peak_v:.4g}, above its cap {vmax:.4g}")
        err = target - q
        fit = (err > FIT_FLOOR * linear) & (err < 0.8 * linear)
        _fail(int(np.sum(fit)) >= 10,
              f"{name}: {kind} servo: {int(np.sum(fit))} steps in the approach (need 10; final error {err[-1]:.3g})")
        t = np.asarray(probe.times, dtype=float)[fit]
        slope, intercept = np.polyfit(t, np.log(err[fit]), 1)
        rate, want = -float(slope), P / dt
        _fail(abs(rate / want - 1.0) <= RATE_RTOL,
              f"{name}: {kind} servo approaches at rate {rate:.3f} /s, the law P / dt = {want:.3f} /s "
              f"(tolerance {RATE_RTOL:.0%})")
        residual = float(np.max(np.abs(np.log(err[fit]) - (slope * t + intercept))))
        _fail(residual <= FIT_LOG_TOL,
              f"{name}: {kind} servo's approach is not exponential: ln(error) leaves the fit by {residual:.3f}")
        peak_effort = float(effort.max())
        _fail(peak_effort <= cap * (1 + EFFORT_RTOL), f"{name}: {kind} servo applied {peak_effort:.4f}, above its cap {cap}")
    return {"slew_velocity": float(np.mean(velocity[slewing])), "slew_steps": n_slew, "slew_deviation": slew_dev,
            "peak_velocity": peak_v, "rate": rate, "rate_law": want, "fit_residual": residual,
            "peak_effort": peak_effort}


def check_servo_step_revolute(name: str, config: dict | None = None) -> dict:
    """:func:`check_servo_step` on the revolute joint (2 pi rad/s, 2.5 N m)."""
    return check_servo_step(name, config, "revolute")


def check_servo_step_prismatic(name: str, config: dict | None = None) -> dict:
    """:func:`check_servo_step` on the prismatic joint (10 m/s, 50 N)."""
    return check_servo_step(name, config, "prismatic")


def check_servo_sag(
    name: str, config: dict | None = None, legs: tuple[int, ...] = (4, 8), any_servo: bool = False
) -> dict:
    """The V-REP servo holds the robot's joints under its own weight: standing on zero targets
    for 3 s (trajectory every 0.1 s), quadruped and octopod at extension 0 and full stroke,
    every revolute joint stays within 3 mrad of 0 and every growth joint within 0.25 mm of
    the extension. (A PD servo creeps: MuJoCo's kp 5 / kv 0.2 reaches 7 mrad and 0.5 mm.)

    Skipped unless the backend's config has ``servo="vrep"`` or ``any_servo=True``.
    """
    out = {}
    with _skips(name):
        ep = EpisodeConfig()
        sim, _ = _vrep_simulator(name, config, ep, any_servo)
        with _closing(sim):
            for n in legs:
                for stage in (0.0, 1.0):
                    _, body = legged_body(n, stage)
                    traj = sim.trajectory(body, np.zeros((ep.control_steps, body.n_controls)))
                    q = joint_positions(body, traj)
                    rev = {j.name: float(np.max(np.abs(q[j.name]))) for j in body.controlled}
                    pri = {j.name: float(np.max(np.abs(q[j.name] - body.extension))) for j in body.growth_joints}
                    worst_r, worst_p = max(rev, key=rev.get), max(pri, key=pri.get)
                    out[f"legs{n}_stage{stage}"] = {"revolute": rev[worst_r], "prismatic": pri[worst_p]}
                    _fail(rev[worst_r] <= SAG_REVOLUTE_TOL,
                          f"{name}: {n} legs, extension {body.extension:.3f} m: {worst_r} sags to "
                          f"{rev[worst_r] * 1000:.2f} mrad on zero targets (tolerance {SAG_REVOLUTE_TOL * 1000:.0f} mrad)")
                    tol_p = max(SAG_PRISMATIC_TOL, float(getattr(sim, "servo_sag_prismatic_tol", 0.0)))
                    _fail(pri[worst_p] <= tol_p,
                          f"{name}: {n} legs, extension {body.extension:.3f} m: {worst_p} leaves the extension by "
                          f"{pri[worst_p] * 1000:.3f} mm (tolerance {tol_p * 1000:.2f} mm)")
    return out


# -- growth within the lifetime (GrowthPlan) ---------------------------------------------------
def _lifetime_simulator(name: str, config: dict | None, episode: EpisodeConfig | None = None) -> Simulator:
    """The backend, if it moves growth joints within an episode (SkipCheck if it does not).

    The core asks the registered factory (``lifetime_growth`` on it, so that nothing is built
    to ask); a factory and a simulator that disagree fail: the core would never hand the
    simulator a plan, or would hand one to a simulator that ignores it.
    """
    sim = make_simulator(name, config, episode)
    declared = bool(getattr(sim, "lifetime_growth", False))
    factory = bool(getattr(get_registry().entry("simulator", name).factory, "lifetime_growth", False))
    if declared != factory:
        sim.close()
        raise ConformanceError(f"{name}: the simulator says lifetime_growth={declared}, its registered factory "
                               f"{factory} (the core asks the factory)")
    if not declared:
        sim.close()
        raise SkipCheck(f"{name}: lifetime_growth is False, it does not move growth joints within an episode")
    return sim


def stage_plan(morph, body: Body, start: float, end: float, steps: int, episodes: int = 1) -> GrowthPlan:
    """A plan whose growth joints ramp from stage ``start`` to ``end`` over ``steps`` control
    steps (:func:`morphdev.development.ramp`), the same for ``episodes`` episodes."""
    n = len(body.growth_joints)
    a, b = np.full((episodes, n), float(start)), np.full((episodes, n), float(end))
    return plan_from_stages(morph, body, a, ramp(a, b, steps))


def _joined(*plans: GrowthPlan) -> GrowthPlan:
    return GrowthPlan(*(np.concatenate(parts) for parts in zip(*(p.arrays() for p in plans))))


def check_growth_ramp(name: str, config: dict | None = None, legs: int = 4) -> dict:
    """A leg grows as its plan says: one episode of the trot whose growth setpoints ramp from
    stage 0 to stage 1 (0.10 to 0.175 m legs, :func:`morphdev.development.ramp`), joint
    positions read from the trajectory. The root and every growth joint start at the plan's
    start (within 1e-6 m), and after each control step every growth joint is within the
    backend's ``growth_ramp_tol`` (default 3 mm) of the setpoint it held during that step.
    Skipped on a backend without ``lifetime_growth``."""
    with _skips(name):
        ep = EpisodeConfig()
        morph, body = legged_body(legs, 0.0)
        plan = stage_plan(morph, body, 0.0, 1.0, ep.control_steps)
        with _closing(_lifetime_simulator(name, config, ep)) as sim:
            tol = float(getattr(sim, "growth_ramp_tol", RAMP_TOL))
            traj = sim.trajectory(body, trot(body, ep.control_steps), growth=plan)
        q = joint_positions(body, traj)
        names = [j.name for j in body.growth_joints]
        got = np.stack([q[j] for j in names], axis=1)  # [T, G]
        _fail(bool(np.all(np.isfinite(got))), f"{name}: non-finite growth joint positions on the ramp")
        start_err = float(np.max(np.abs(got[0] - plan.start[0])))
        height_err = abs(float(link_origins(body, traj)[0, 0, 2]) - float(plan.start_height[0]))
        _fail(start_err <= PLAN_START_TOL and height_err <= PLAN_START_TOL,
              f"{name}: the ramp's episode starts {start_err:.3g} m from the plan's growth joints' start and "
              f"{height_err:.3g} m from its start height (tolerance {PLAN_START_TOL:g} m)")
        lag = got[1:] - plan.setpoints[0]  # position after control step k - the setpoint held during it
        k, g = np.unravel_index(int(np.argmax(np.abs(lag))), lag.shape)
        worst = float(abs(lag[k, g]))
        _fail(worst <= tol,
              f"{name}: {names[g]} is {lag[k, g] * 1000:+.2f} mm from its ramp's setpoint "
              f"{plan.setpoints[0, k, g]:.4f} m after control step {k} (tolerance {tol * 1000:.1f} mm)")
    return {"max_lag": worst, "tolerance": tol, "grown": float(np.mean(got[-1] - got[0]))}


def check_growth_plans(name: str, config: dict | None = None, legs: int = 4) -> dict:
    """Every episode of a batch lives its own plan: a batch of two trot episodes on the body at
    stage 0.5, one growing from stage 0 to 1 and one shrinking from 1 to 0, starts each at its
    own height (the front points' start z differ by the plans' start heights, within 1e-9 m),
    ends them apart, and gives each the fitness it gets in a batch of its own;
    ``simulate_policy`` replaying the trot on the second plan gives that fitness too. A plan
    holding the body's own start and setpoints gives ``simulate_batch``'s result without a
    plan. Fitness within the backend's declared determinism (bitwise or its tolerance).
    Skipped on a backend without ``lifetime_growth``."""
    with _skips(name):
        ep = EpisodeConfig()
        morph, body = legged_body(legs, 0.5)
        steps = ep.control_steps
        up, down = stage_plan(morph, body, 0.0, 1.0, steps), stage_plan(morph, body, 1.0, 0.0, steps)
        own = GrowthPlan(np.tile(body.growth_setpoints, (1, 1)), np.tile(body.growth_setpoints, (1, steps, 1)),
                         np.array([body.start_height]))
        gait = trot(body, steps)
        targets = np.stack([gait, gait])
        with _closing(_lifetime_simulator(name, config, ep)) as sim:
            declared = getattr(sim, "deterministic", 1e-9)

            def fitness(raw):
                _fail(not np.any(raw.unstable), f"{name}: a trot episode with a growth plan blew up")
                return fitness_from(raw.front_start, raw.front_end, raw.unstable, ep)[0]

            both = sim.simulate_batch(body, targets, growth=_joined(up, down))
            alone = [sim.simulate_batch(body, targets[:1], growth=plan) for plan in (up, down)]
            policy = sim.simulate_policy(body, lambda k, obs: gait[k], growth=down)
            planned = sim.simulate_batch(body, targets[:1], growth=own)
            plain = sim.simulate_batch(body, targets[:1])
        rise = float(both.front_start[0, 2] - both.front_start[1, 2])
        want = float(up.start_height[0] - down.start_height[0])
        _fail(abs(rise - want) <= 1e-9 and np.allclose(both.front_start[0, :2], both.front_start[1, :2], atol=1e-9),
              f"{name}: two plans in one batch start the front points {both.front_start[0]} and {both.front_start[1]}; "
              f"their start heights differ by {want:+.4f} m")
        _fail(not np.allclose(both.front_end[0], both.front_end[1], atol=1e-6),
              f"{name}: a growing and a shrinking body end the same trot at the same point {both.front_end[0]}")
        out = {"declared": declared, "start_rise": rise}
        batch = fitness(both)
        for label, a, b in (("growing, in a batch and alone", batch[:1], fitness(alone[0])),
                            ("shrinking, in a batch and alone", batch[1:], fitness(alone[1])),
                            ("shrinking, simulate_policy and simulate_batch", batch[1:], fitness(policy)),
                            ("the body's own plan and no plan", fitness(planned), fitness(plain))):
            ok, diff = _same(a, b, declared)
            out[label] = diff
            _fail(ok, f"{name}: {label}: fitness differs by {diff:.3g} (declared determinism: {declared})")
        ok, diff = _same(planned.front_start, plain.front_start, declared)
        _fail(ok, f"{name}: the body's own plan starts the front point {diff:.3g} m from no plan's")
    return out


#: Every check, in the order the suite runs them.
CHECKS: dict[str, Callable[..., dict]] = {
    "total_mass": check_total_mass,
    "standing_height": check_standing_height,
    "prismatic_holds": check_prismatic_holds,
    "joint_ranges": check_joint_ranges,
    "step_response": check_step_response,
    "effort_caps": check_effort_caps,
    "determinism": check_determinism,
    "random_controls": check_random_controls,
    "forward_gait": check_forward_gait,
    "blowup_flagged": check_blowup_flagged,
    "policy_matches_batch": check_policy_matches_batch,
    "root_path": check_root_path,
    "servo_step_revolute": check_servo_step_revolute,
    "servo_step_prismatic": check_servo_step_prismatic,
    "servo_sag": check_servo_sag,
    "growth_ramp": check_growth_ramp,
    "growth_plans": check_growth_plans,
}


def run_all(name: str, config: dict | None = None) -> dict[str, dict | str]:
    """Run every check on ``name``: {check: measurements, or "skipped: ..." }; raises on failure."""
    results: dict[str, dict | str] = {}
    for key, check in CHECKS.items():
        try:
            results[key] = check(name, config)
        except SkipCheck as err:
            results[key] = f"skipped: {err}"
    return results
