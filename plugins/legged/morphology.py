"""The paper's robots as one family: a body box with left/right leg pairs along x, each leg a
chain swing joint - coxa - lift joint - femur - prismatic joint - tibia.

Two layouts (``layout``): ``scene``, the authors' V-REP robots number for number
(:mod:`.scene`, docs/morphology.md), and ``compact``, morphdev's earlier layout
(:mod:`.compact`). In both, the paper's leg length is femur + tibia = 0.10 m + e, where e is
the prismatic extension.

What grows with the stage is ``grows``: ``leg_length`` (the paper: the prismatic extension
``stage * stroke``), ``range_of_motion`` (legs at full length; the revolute limits are
``+-joint_range_deg * (f + (1 - f) * stage)`` with f = ``range_start_fraction``) or
``torque`` (legs at full length; the revolute cap is ``max_torque * (f + (1 - f) * stage)``
with f = ``torque_start_fraction``). Backends compile limits and caps from the body, so the
three work on every backend.
"""
from __future__ import annotations

import math

from morphdev.body import Body
from morphdev.morphology import GrowthQuantity, Morphology

from . import compact, scene
from .config import LeggedConfig

__all__ = ["LeggedConfig", "LeggedMorphology"]


class LeggedMorphology(Morphology):
    """The paper's robots: ``legs`` = 4, 6, 8 (``morph=quadruped|hexapod|octopod``)."""

    #: The paper's leg length (femur + tibia + extension), whatever ``grows`` is.
    quantity = GrowthQuantity("leg_length_m", "m", "leg")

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

    def description(self) -> dict:
        """The leg count and what grows, for best.json and summary.json."""
        return {"legs": self.config.legs, "grows": self.config.grows}

    def growth_quantity(self, stage: float) -> float:
        """Leg length in the paper's sense (m): femur + tibia + extension."""
        return 2 * self.config.segment_length + self.extension(stage)

    def standing_height(self, stage: float) -> float:
        """Predicted body-centre height standing on straight legs (the feet on the ground)."""
        c = self.config
        if c.layout == "scene":
            return scene.foot_drop(c) + self.extension(stage)
        return c.segment_length + self.extension(stage)

    def body(self, stage: float) -> Body:
        c = self.config
        ext = self.extension(stage)
        rng, torque = self.joint_range(stage), self.torque(stage)
        if c.layout == "scene":
            links = scene.scene_links(c, rng, torque)
            start_height = self.standing_height(stage) + c.start_clearance
            front = (c.head_x - c.body_center_x, 0.0, 0.0)
            front_x0 = c.head_x
        else:
            links = compact.compact_links(c, rng, torque)
            start_height = self.standing_height(stage) + compact.CLEARANCE
            front = (c.body_size[0] / 2, 0.0, 0.0)
            front_x0 = front[0]
        return Body(
            name=f"legged{c.legs}",
            links=tuple(links),
            start_height=start_height,
            extension=ext,
            front=front,
            stage=float(stage),
            friction=c.friction,
            front_x0=front_x0,
            params={"leg_length": self.growth_quantity(stage), "grows": c.grows,
                    "joint_range_deg": math.degrees(rng), "max_torque": torque},
        )
