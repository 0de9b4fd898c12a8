"""Bodies checked before they run: every morphology's start pose, engine-neutrally.

A body that starts inside the ground is shot out of it by the first physics step, and its
run's fitness means nothing; a link with a mass or inertia that is not positive and finite
makes an engine blow up or abort. :func:`check_body` refuses both with one line naming the
morphology and what is wrong, before any episode (``morphdev.experiment.plan`` checks the
bodies at stages 0 and 1; a development's bodies lie between them).

The start pose is the Body's own convention: every frame axis-aligned, the root at
``(0, 0, start_height)``, controlled joints at 0, growth joints at their setpoints; boxes are
then axis-aligned too, so the lowest point is exact. Links collide with the ground only,
never with each other, so links that overlap at the start are not a fault.
"""
from __future__ import annotations

import math

import numpy as np

from .body import Body
from .config import ConfigError

#: How far the lowest point may start below the ground (m): rounding only.
BELOW_GROUND_TOL = 1e-6
#: How far above the ground the lowest point may start (m): a body dropped from higher lands
#: with a blow the authors' robots never took (their feet start 0.5 mm up).
ABOVE_GROUND_TOL = 0.01


def link_positions(body: Body) -> dict[str, np.ndarray]:
    """Each link frame's world position at the start pose."""
    out: dict[str, np.ndarray] = {}
    for link in body.links:
        if link.parent is None:
            out[link.name] = np.array([0.0, 0.0, body.start_height])
            continue
        at = out[link.parent] + np.asarray(link.origin, dtype=float)
        joint = link.joint
        if joint is not None and joint.role == "growth" and joint.kind == "prismatic":
            at = at + body.setpoint(joint) * np.asarray(joint.axis, dtype=float)
        out[link.name] = at
    return out


def lowest_point(body: Body) -> tuple[float, str]:
    """The start pose's lowest z (m) and the link it belongs to.

    A revolute growth joint turns its subtree, so its links' boxes are no longer axis-aligned:
    such a body is measured as if the joint were at 0 (the legged family has none).
    """
    where = link_positions(body)
    best = (math.inf, "")
    for link in body.links:
        z = where[link.name][2] + link.center[2] - link.size[2] / 2
        if z < best[0]:
            best = (float(z), link.name)
    return best


def check_body(body: Body, label: str) -> None:
    """Refuse (``ConfigError``, one line starting with ``label``) a body that starts inside
    the ground or far above it, or has a link whose mass or inertia is not positive and finite."""
    for link in body.links:
        moments = link.principal_inertia()
        if not (math.isfinite(link.mass) and link.mass > 0):
            raise ConfigError(f"{label}: link {link.name} has mass {link.mass} kg; every link needs a positive, "
                              "finite mass")
        if not all(math.isfinite(m) and m > 0 for m in moments):
            raise ConfigError(f"{label}: link {link.name} has inertia {tuple(moments)} kg m^2; every moment must "
                              "be positive and finite")
    z, name = lowest_point(body)
    if z < -BELOW_GROUND_TOL:
        raise ConfigError(f"{label}: the body starts {-z * 1000:.1f} mm inside the ground (link {name}'s lowest "
                          f"point at z = {z:.4f} m at start height {body.start_height:.4f} m); its start height "
                          "must put the lowest point at or just above z = 0")
    if z > ABOVE_GROUND_TOL:
        raise ConfigError(f"{label}: the body starts {z * 1000:.1f} mm above the ground (link {name}'s lowest "
                          f"point); it would drop onto it: start at most {ABOVE_GROUND_TOL * 1000:.0f} mm up")
