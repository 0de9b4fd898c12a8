"""morphdev's earlier layout (``morph.layout=compact``), kept so that results computed with it
stay reproducible: hips on the body's side edges, coxa 0.05 m outward, femur hanging from the
coxa's end, tibia sliding alongside the femur; pairs 0.29 m apart centred on the body.

Its own numbers are fixed here (they are not the scenes'): segment width 0.025 m, pair
spacing 0.29 m, 1 mm start clearance, lift axes mirrored left/right (+x on left legs), swing
axes +z on left legs; the front point is the centre of the body's front edge.
"""
from __future__ import annotations

from morphdev.body import Joint, Link

from .config import LeggedConfig

WIDTH = 0.025
PAIR_SPACING = 0.29
CLEARANCE = 0.001


def pair_positions(legs: int) -> list[float]:
    """x of each pair, front to back, centred on the body."""
    pairs = legs // 2
    return [(i - (pairs - 1) / 2) * PAIR_SPACING for i in range(pairs)][::-1]


def compact_links(c: LeggedConfig, rng: float, torque: float) -> list[Link]:
    """Body and legs; legs front to back, left before right (the controller's order)."""
    L, t, m = c.segment_length, c.segment_thickness, c.segment_mass
    bx, by, bz = c.body_size
    scene = c.inertia == "scene"
    seg_inertia = lambda per_mass: tuple(float(v) * m for v in per_mass) if scene else None
    links = [Link("body", None, (0.0, 0.0, 0.0), (bx, by, bz), (0.0, 0.0, 0.0), c.body_mass,
                  inertia=tuple(float(v) * c.body_mass for v in c.inertia_body) if scene else None)]
    for i, x in enumerate(pair_positions(c.legs)):
        for side, sy in (("l", 1.0), ("r", -1.0)):
            leg = f"leg{i}{side}"
            links.append(Link(
                f"{leg}_coxa", "body", (x, sy * by / 2, 0.0), (WIDTH, L, t), (0.0, sy * L / 2, 0.0), m,
                Joint(f"{leg}_swing", "revolute", (0.0, 0.0, sy), -rng, rng, torque, max_velocity=c.max_velocity),
                inertia=seg_inertia(c.inertia_coxa),
            ))
            links.append(Link(
                f"{leg}_femur", f"{leg}_coxa", (0.0, sy * L, 0.0), (WIDTH, t, L), (0.0, 0.0, -L / 2), m,
                Joint(f"{leg}_lift", "revolute", (sy, 0.0, 0.0), -rng, rng, torque, max_velocity=c.max_velocity),
                inertia=seg_inertia(c.inertia_segment),
            ))
            links.append(Link(
                f"{leg}_tibia", f"{leg}_femur", (0.0, 0.0, 0.0), (WIDTH, t, L), (0.0, 0.0, -L / 2), m,
                Joint(f"{leg}_extend", "prismatic", (0.0, 0.0, -1.0), 0.0, c.stroke, c.max_force, "growth",
                      max_velocity=c.max_extension_velocity),
                inertia=seg_inertia(c.inertia_segment),
            ))
    return links
