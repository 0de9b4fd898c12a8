"""The spider: a square body with legs on all four edges, each pointing straight outward.

It follows the conventions of :mod:`morphdev.body` (every frame axis-aligned at zero pose),
so every backend compiles it as it compiles the paper's robots. Each leg is the paper's
chain, laid out along its own outward direction ``d`` (one of +x, -x, +y, -y):

- coxa: a box ``segment_length`` long along ``d`` from the hip on the body's edge; the hip's
  revolute joint (``<leg>_swing``) turns about the vertical axis +z (counter-clockwise seen
  from above, for every leg);
- femur: hangs down from the coxa's outer end; its revolute joint (``<leg>_lift``) turns
  about the horizontal axis ``(d_y, -d_x, 0)``, so a positive angle moves the foot outward;
- tibia: slides down along the femur on a prismatic joint (axis -z), held at the growth
  extension: leg length hip to foot tip = 2 * segment_length + extension.

Legs are listed front edge, back edge, left edge, right edge (the controller's output order),
spread evenly along each edge. ``edge_legs = [1, 1, 2, 2]`` gives six legs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from morphdev.body import Body, Joint, Link
from morphdev.config import ConfigError, bounded
from morphdev.morphology import GrowthQuantity, Morphology

# Edge name, outward direction (x, y) of its legs.
EDGES = (("front", (1.0, 0.0)), ("back", (-1.0, 0.0)), ("left", (0.0, 1.0)), ("right", (0.0, -1.0)))


@dataclass
class SpiderConfig:
    """The spider's parameters; segment sizes, masses and servo caps are the paper's."""

    edge_legs: list = bounded([1, 1, 2, 2], ge=0, le=4, help="legs on the front, back, left and right edges")
    body_size: list = bounded([0.30, 0.30, 0.01], gt=0.0, help="body box x, y, z (m)")
    body_mass: float = bounded(2.0, gt=0.0, help="body mass (kg)")
    edge_spread: float = bounded(0.5, gt=0.0, le=1.0, help="fraction of each edge the legs spread over")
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

    def check(self, prefix: str) -> None:
        if len(self.edge_legs) != 4:
            raise ConfigError(f"{prefix}.edge_legs={self.edge_legs}: needs 4 counts (front, back, left, right)")
        if sum(self.edge_legs) < 1:
            raise ConfigError(f"{prefix}.edge_legs={self.edge_legs}: needs at least one leg")
        if len(self.body_size) != 3:
            raise ConfigError(f"{prefix}.body_size={self.body_size}: needs 3 numbers (x, y, z)")


class SpiderMorphology(Morphology):
    """A spider-like robot whose legs point out of all four edges of a square body."""

    #: What growth_quantity measures: history.csv's column, and the progress line's "leg ... m".
    quantity = GrowthQuantity("leg_length_m", "m", "leg")

    def extension(self, stage: float) -> float:
        return float(min(max(stage, 0.0), 1.0) * self.config.stroke)

    def growth_quantity(self, stage: float) -> float:
        """Leg length hip to foot tip (m): 2 segments + extension."""
        return 2 * self.config.segment_length + self.extension(stage)

    def hips(self) -> list[tuple[str, tuple[float, float], tuple[float, float]]]:
        """(leg name, hip (x, y) on the body's edge, outward direction) for every leg."""
        c = self.config
        half = (c.body_size[0] / 2, c.body_size[1] / 2)
        out = []
        for (edge, d), n in zip(EDGES, c.edge_legs):
            along = 1 if d[0] else 0  # the edge runs along y for front/back legs, along x for side legs
            length = c.body_size[along]
            for i in range(n):
                offset = ((i + 0.5) / n - 0.5) * length * c.edge_spread
                hip = [0.0, 0.0]
                hip[1 - along] = d[1 - along] * half[1 - along]
                hip[along] = -offset + 0.0  # (+ 0.0: no -0.0) front/back edges: left before right; sides: front before back
                out.append((f"{edge}{i}", (hip[0], hip[1]), d))
        return out

    def body(self, stage: float) -> Body:
        c = self.config
        ext = self.extension(stage)
        L, w, t, m = c.segment_length, c.segment_width, c.segment_thickness, c.segment_mass
        rng = math.radians(c.joint_range_deg)
        bx, by, bz = c.body_size
        links = [Link("body", None, (0.0, 0.0, 0.0), (bx, by, bz), (0.0, 0.0, 0.0), c.body_mass)]
        for leg, (hx, hy), (dx, dy) in self.hips():
            # A box long along d, wide across it; the hanging segments are thin along d.
            coxa_size = (L, w, t) if dx else (w, L, t)
            hang_size = (t, w, L) if dx else (w, t, L)
            links.append(Link(
                f"{leg}_coxa", "body", (hx, hy, 0.0), coxa_size, (dx * L / 2, dy * L / 2, 0.0), m,
                Joint(f"{leg}_swing", "revolute", (0.0, 0.0, 1.0), -rng, rng, c.max_torque),
            ))
            links.append(Link(
                f"{leg}_femur", f"{leg}_coxa", (dx * L, dy * L, 0.0), hang_size, (0.0, 0.0, -L / 2), m,
                Joint(f"{leg}_lift", "revolute", (dy, -dx, 0.0), -rng, rng, c.max_torque),
            ))
            links.append(Link(
                f"{leg}_tibia", f"{leg}_femur", (0.0, 0.0, 0.0), hang_size, (0.0, 0.0, -L / 2), m,
                Joint(f"{leg}_extend", "prismatic", (0.0, 0.0, -1.0), 0.0, c.stroke, c.max_force, "growth"),
            ))
        return Body(
            name=f"spider{sum(c.edge_legs)}",
            links=tuple(links),
            start_height=L + ext + c.start_clearance,
            extension=ext,
            front=(bx / 2, 0.0, 0.0),
            stage=float(stage),
            friction=c.friction,
            params={"leg_length": self.growth_quantity(stage)},
        )
