"""The authors' robots, as their V-REP scenes build them (docs/paper.md).

Frames: x forward (the head at +x), y left, z up; the root frame is the body's centre. For a
right leg (y < 0; left legs mirror y):

- swing joint at (pair x, -hip_y, -hip_drop) from the body centre, axis +z on right legs and
  -z on left legs (so a positive target moves both feet forward);
- coxa: a horizontal box (width x segment_length x thickness), centred ``coxa_center``
  outward of the swing axis;
- lift joint ``coxa_reach`` outward of the swing axis, at the same height, axis -x on every
  leg (not mirrored: a positive target moves a right foot outward, a left foot inward);
- femur: a vertical box centred ``femur_offset`` outward of the lift joint, reaching
  ``femur_above`` above it;
- prismatic joint at the femur's lower end, sliding along -z (the growth);
- tibia: the same box in series below the femur, lowered by the extension e.

The foot's lowest point is ``hip_drop + (segment_length - femur_above) + segment_length + e``
below the body's centre (0.0885 m + e), and the body starts ``start_clearance`` higher
(z = 0.089 m + e: feet 0.5 mm above the ground). The head (the fitness point) is at
``head_x``; its 3 g are added to the body's mass (its box never touches the ground while
the body is up, so it is not built as a separate link).
"""
from __future__ import annotations

import math

from morphdev.body import Joint, Link

from .config import LeggedConfig


def _scaled(per_mass: list, mass: float) -> tuple[float, float, float]:
    return tuple(float(v) * mass for v in per_mass)


def foot_drop(c: LeggedConfig) -> float:
    """The foot's lowest point below the body's centre at extension 0 (m)."""
    return c.hip_drop + (c.segment_length - c.femur_above) + c.segment_length


def scene_links(c: LeggedConfig, rng: float, torque: float) -> list[Link]:
    """Body and legs; legs front to back, left before right (the controller's order).

    ``rng`` is the targets' span +- (rad); the joints themselves turn within
    +-max(``joint_limit_deg``, rng) (the scenes' joints are effectively unlimited), except
    when the range of motion is what grows: then the joints stop at the targets' span.
    """
    limit = rng if c.grows == "range_of_motion" else max(math.radians(c.joint_limit_deg), rng)
    revolute = dict(target_lower=-rng, target_upper=rng, max_velocity=c.max_velocity)
    L, w, t, m = c.segment_length, c.segment_width, c.segment_thickness, c.segment_mass
    inertia = c.scene_inertia
    body_mass = c.body_mass + c.head_mass
    links = [Link("body", None, (0.0, 0.0, 0.0), tuple(c.body_size), (0.0, 0.0, 0.0), body_mass,
                  inertia=_scaled(c.inertia_body, body_mass) if inertia else None)]
    coxa_inertia = _scaled(c.inertia_coxa, m) if inertia else None
    segment_inertia = _scaled(c.inertia_segment, m) if inertia else None
    for i, px in enumerate(c.pairs()):
        x = float(px) - c.body_center_x
        for side, sy in (("l", 1.0), ("r", -1.0)):
            leg = f"leg{i}{side}"
            links.append(Link(
                f"{leg}_coxa", "body", (x, sy * c.hip_y, -c.hip_drop), (w, L, t), (0.0, sy * c.coxa_center, 0.0), m,
                Joint(f"{leg}_swing", "revolute", (0.0, 0.0, -sy), -limit, limit, torque, **revolute),
                inertia=coxa_inertia,
            ))
            links.append(Link(
                f"{leg}_femur", f"{leg}_coxa", (0.0, sy * c.coxa_reach, 0.0), (w, t, L),
                (0.0, sy * c.femur_offset, c.femur_above - L / 2), m,
                Joint(f"{leg}_lift", "revolute", (-1.0, 0.0, 0.0), -limit, limit, torque, **revolute),
                inertia=segment_inertia,
            ))
            links.append(Link(
                f"{leg}_tibia", f"{leg}_femur", (0.0, sy * c.femur_offset, c.femur_above - L), (w, t, L),
                (0.0, 0.0, -L / 2), m,
                Joint(f"{leg}_extend", "prismatic", (0.0, 0.0, -1.0), 0.0, c.stroke, c.max_force, "growth",
                      max_velocity=c.max_extension_velocity),
                inertia=segment_inertia,
            ))
    return links
