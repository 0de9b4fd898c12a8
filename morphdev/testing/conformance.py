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

from morphdev.body import Body
from morphdev.episode import EpisodeConfig, fitness_from
from morphdev.registry import get_registry
from morphdev.simulator import Simulator

from .gaits import trot
from .kinematics import joint_positions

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
EXTENSION_TOL = 0.005  # a growth joint holds its extension within 5 mm under load (m)
FORWARD_MIN = 0.1  # the fixed trot moves the front at least this far in one episode (m)
# Fine episodes for timing checks: a control step of 10 ms gives trajectory samples every 10 ms.
FINE_DT = 0.01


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


def check_effort_caps(name: str, config: dict | None = None, legs: int = 4) -> dict:
    """The servo effort never exceeds the joint's ``max_effort``: the 45-degree step, targets
    beyond the range, and the growth joint at full stroke under load (needs ``probe_joint``)."""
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
        caps = {j.name: j.max_effort for _, j in body.joints}
        with _closing(make_simulator(name, config, ep)) as sim:
            for joint, targets in cases:
                probe = sim.probe_joint(body, joint, targets)
                peak = float(np.max(np.abs(probe.efforts)))
                out[joint] = max(out.get(joint, 0.0), peak)
                _fail(np.all(np.isfinite(probe.efforts)), f"{name}: {joint}: non-finite efforts")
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
            fit, bad = fitness_from(raw.front_start, raw.front_end, raw.unstable, sim.episode)
            _fail(np.all(np.isfinite(fit)), f"{name}: NaN fitness at stage {stage}")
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


def check_blowup_flagged(name: str, config: dict | None = None, legs: int = 4) -> dict:
    """Non-finite targets never raise: the episode is flagged unstable (or stays finite), and
    the next episode is unaffected (the same fitness as before, per the declared determinism)."""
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
        fit, bad = fitness_from(raw.front_start, raw.front_end, raw.unstable, sim.episode)
        _fail(bool(np.all(np.isfinite(fit))), f"{name}: NaN targets gave a NaN fitness")
        after, _ = _fitness(sim, body, good)
        ok, diff = _same(before, after, getattr(sim, "deterministic", 1e-9))
        _fail(ok, f"{name}: an episode after a blow-up differs by {diff:.3g} from before it")
    return {"flagged": bool(bad[0])}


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
