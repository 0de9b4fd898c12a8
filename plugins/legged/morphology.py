"""A body box with left/right leg pairs along x; each leg a chain of three box segments.

Geometry (documented in docs/morphology.md; every frame axis-aligned at zero pose):

- Body: box ``body_size`` centred at the root origin, mass ``body_mass``.
- Pairs stand ``pair_spacing`` apart along x, centred on the body (quadruped x = +-0.145,
  hexapod 0, +-0.29, octopod +-0.145, +-0.435). A hip sits on each long side edge,
  y = +-body_size[1] / 2, at the body's mid-height.
- Segment 1 (the coxa) runs horizontally outward from the hip along +-y; revolute 1 at
  the hip turns it about the vertical axis (the leg swings forward/back).
- Segment 2 hangs from segment 1's outer end, pointing down; revolute 2 there turns it about
  the x axis (the leg lifts sideways). Axes are mirrored left/right, so a positive target
  moves both legs of a pair alike (swing: foot backwards; lift: foot outwards).
- Segment 3 slides along segment 2 on the prismatic joint (axis -z): at extension 0 it lies
  alongside segment 2, at extension e its lower end, the foot tip, is e lower.
- Leg length, hip to foot tip along the chain = segment 1 + segment 2 + extension
  = 0.05 + 0.05 + e = 0.10 m + e. Standing on straight legs the body's centre is
  ``segment_length + e`` above the ground (the foot tip is segment 2's length below the hip).
- Each segment is a box 0.05 long (along its own direction) x 0.025 x 0.005, 0.25 kg.

What grows with the stage is ``grows``: ``leg_length`` (the paper: the prismatic extension
``stage * stroke``), ``range_of_motion`` (legs at full length; the revolute limits are
``+-joint_range_deg * (f + (1 - f) * stage)`` with f = ``range_start_fraction``) or
``torque`` (legs at full length; the revolute cap is ``max_torque * (f + (1 - f) * stage)``
with f = ``torque_start_fraction``). Backends compile limits and caps from the body, so the
three work on every backend.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from morphdev.body import Body, Joint, Link
from morphdev.config import ConfigError, bounded
from morphdev.morphology import Morphology


@dataclass
class LeggedConfig:
    """The legged family's parameters; defaults are the quadruped of the paper."""

    legs: int = bounded(4, ge=2, help="number of legs (an even number: left/right pairs)")
    body_size: list = bounded([0.30, 0.15, 0.01], gt=0.0, help="body box x, y, z (m)")
    body_mass: float = bounded(2.0, gt=0.0, help="body mass (kg)")
    pair_spacing: float = bounded(0.29, gt=0.0, help="distance between neighbouring leg pairs (m)")
    segment_length: float = bounded(0.05, gt=0.0, help="segment length along the leg (m)")
    segment_width: float = bounded(0.025, gt=0.0, help="segment width (m)")
    segment_thickness: float = bounded(0.005, gt=0.0, help="segment thickness (m)")
    segment_mass: float = bounded(0.25, gt=0.0, help="mass of each segment (kg)")
    joint_range_deg: float = bounded(90.0, gt=0.0, le=180.0, help="revolute range +- (deg)")
    max_torque: float = bounded(2.5, gt=0.0, help="revolute servo cap (N m)")
    max_force: float = bounded(50.0, gt=0.0, help="prismatic servo cap (N)")
    stroke: float = bounded(0.075, ge=0.0, help="prismatic stroke = leg growth (m)")
    friction: float = bounded(1.0, ge=0.0, help="sliding friction coefficient of the robot")
    start_clearance: float = bounded(0.001, ge=0.0, help="extra start height above the ground (m)")
    grows: str = bounded("leg_length", choices=["leg_length", "range_of_motion", "torque"],
                         help="what the growth stage develops (the other two stay at their final value)")
    range_start_fraction: float = bounded(
        0.25, gt=0.0, le=1.0, help="grows=range_of_motion: revolute range at stage 0, as a fraction of the final")
    torque_start_fraction: float = bounded(
        0.25, gt=0.0, le=1.0, help="grows=torque: revolute servo cap at stage 0, as a fraction of the final")

    def check(self, prefix: str) -> None:
        if self.legs % 2:
            raise ConfigError(f"{prefix}.legs={self.legs}: must be even (legs stand in left/right pairs)")
        if len(self.body_size) != 3:
            raise ConfigError(f"{prefix}.body_size={self.body_size}: needs 3 numbers (x, y, z)")


class LeggedMorphology(Morphology):
    """The paper's robots: ``legs`` = 4, 6, 8 with body 0.30/0.60/0.90 m long."""

    def extension(self, stage: float) -> float:
        """Prismatic extension (m): grows with the stage only when ``grows`` is leg_length."""
        if self.config.grows != "leg_length":
            return float(self.config.stroke)
        return float(min(max(stage, 0.0), 1.0) * self.config.stroke)

    def _scale(self, stage: float, quantity: str, start_fraction: float) -> float:
        if self.config.grows != quantity:
            return 1.0
        s = min(max(stage, 0.0), 1.0)
        return start_fraction + (1.0 - start_fraction) * s

    def joint_range(self, stage: float) -> float:
        """Revolute limit +- (rad) at ``stage``."""
        c = self.config
        return math.radians(c.joint_range_deg) * self._scale(stage, "range_of_motion", c.range_start_fraction)

    def torque(self, stage: float) -> float:
        """Revolute servo cap (N m) at ``stage``."""
        c = self.config
        return c.max_torque * self._scale(stage, "torque", c.torque_start_fraction)

    def growth_quantity(self, stage: float) -> float:
        """Leg length hip to foot tip (m): 2 segments + extension."""
        return 2 * self.config.segment_length + self.extension(stage)

    def pair_positions(self) -> list[float]:
        pairs = self.config.legs // 2
        return [(i - (pairs - 1) / 2) * self.config.pair_spacing for i in range(pairs)][::-1]

    def body(self, stage: float) -> Body:
        c = self.config
        ext = self.extension(stage)
        L, w, t, m = c.segment_length, c.segment_width, c.segment_thickness, c.segment_mass
        rng, torque = self.joint_range(stage), self.torque(stage)
        bx, by, bz = c.body_size
        links = [Link("body", None, (0.0, 0.0, 0.0), (bx, by, bz), (0.0, 0.0, 0.0), c.body_mass)]
        # Legs front to back, left before right, so controller outputs follow that order.
        for i, x in enumerate(self.pair_positions()):
            for side, sy in (("l", 1.0), ("r", -1.0)):
                leg = f"leg{i}{side}"
                links.append(Link(
                    f"{leg}_coxa", "body", (x, sy * by / 2, 0.0), (w, L, t), (0.0, sy * L / 2, 0.0), m,
                    Joint(f"{leg}_swing", "revolute", (0.0, 0.0, sy * 1.0), -rng, rng, torque),
                ))
                links.append(Link(
                    f"{leg}_femur", f"{leg}_coxa", (0.0, sy * L, 0.0), (w, t, L), (0.0, 0.0, -L / 2), m,
                    Joint(f"{leg}_lift", "revolute", (sy * 1.0, 0.0, 0.0), -rng, rng, torque),
                ))
                links.append(Link(
                    f"{leg}_tibia", f"{leg}_femur", (0.0, 0.0, 0.0), (w, t, L), (0.0, 0.0, -L / 2), m,
                    Joint(f"{leg}_extend", "prismatic", (0.0, 0.0, -1.0), 0.0, c.stroke, c.max_force, "growth"),
                ))
        return Body(
            name=f"legged{c.legs}",
            links=tuple(links),
            start_height=L + ext + c.start_clearance,
            extension=ext,
            front=(bx / 2, 0.0, 0.0),
            stage=float(stage),
            friction=c.friction,
            params={"leg_length": self.growth_quantity(stage), "grows": c.grows,
                    "joint_range_deg": math.degrees(rng), "max_torque": torque},
        )

    def standing_height(self, stage: float) -> float:
        """Predicted body-centre height standing on straight legs (the foot tip on the ground)."""
        return self.config.segment_length + self.extension(stage)
