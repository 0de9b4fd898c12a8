"""The legged family's settings: every number of the authors' scenes is a key.

The defaults are the authors' quadruped (docs/paper.md); the options
``conf/morph/hexapod.yaml`` and ``octopod.yaml`` beside the plugin change only the leg
count, the body's length, mass and centre, and the pair positions. Positions are in the
scenes' world frame (x forward, the head at +x, y left, z up) and, for one leg, are given
for a right leg (y < 0); left legs mirror y.
"""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.config import ConfigError, bounded

LAYOUTS = ("scene", "compact")
# The scenes' pair positions by leg count (x of the swing axes, front to back).
SCENE_PAIRS = {4: [0.145, -0.145], 6: [0.145, -0.145, -0.445], 8: [0.145, -0.145, -0.435, -0.725]}
# Other leg counts: pairs this far apart behind the front pair.
DEFAULT_PAIR_SPACING = 0.29
INERTIAS = ("auto", "box", "scene")


@dataclass
class LeggedConfig:
    """The legged family's parameters; defaults are the authors' quadruped."""

    legs: int = bounded(4, ge=2, help="number of legs (an even number: left/right pairs)")
    layout: str = bounded(
        "scene", choices=list(LAYOUTS),
        help="scene: the authors' robots; compact: morphdev's earlier layout (docs/morphology.md)")
    inertia: str = bounded(
        "auto", choices=list(INERTIAS),
        help="link inertia: scene (the scenes' values), box (solid boxes), auto (scene for layout=scene, box for compact)")
    # The body and head.
    body_size: list = bounded([0.30, 0.15, 0.01], gt=0.0, help="body box x, y, z (m)")
    body_mass: float = bounded(2.0, gt=0.0, help="body mass (kg)")
    body_center_x: float = bounded(0.0, help="scene: x of the body's centre (m); longer bodies extend backwards")
    pair_x: list = bounded(
        [], help="scene: x of each leg pair's swing axes, front to back (m); [] = the scenes' pairs for `legs`")
    head_x: float = bounded(0.16, help="scene: x of the head's centre, the fitness point (m)")
    head_size: list = bounded([0.02, 0.02, 0.01], gt=0.0, help="scene: head box x, y, z (m)")
    head_mass: float = bounded(0.00314, ge=0.0, help="scene: head mass (kg), carried by the body")
    # One leg.
    hip_y: float = bounded(0.086, gt=0.0, help="scene: distance of the swing axes from the centre line (m)")
    hip_drop: float = bounded(0.001, ge=0.0, help="scene: swing and lift joints below the body's centre (m)")
    coxa_reach: float = bounded(0.073, gt=0.0, help="scene: swing axis to lift joint, outward (m)")
    coxa_center: float = bounded(0.0365, gt=0.0, help="scene: swing axis to the coxa box's centre, outward (m)")
    femur_offset: float = bounded(0.018, ge=0.0, help="scene: lift joint to femur and tibia centres, outward (m)")
    femur_above: float = bounded(0.0125, ge=0.0, help="scene: how far the femur reaches above the lift joint (m)")
    segment_length: float = bounded(0.05, gt=0.0, help="segment length along the leg (m)")
    segment_width: float = bounded(0.02, gt=0.0, help="segment width (m)")
    segment_thickness: float = bounded(0.005, gt=0.0, help="segment thickness (m)")
    segment_mass: float = bounded(0.25, gt=0.0, help="mass of each segment (kg)")
    start_clearance: float = bounded(0.0005, ge=0.0, help="scene: feet above the ground at the start (m)")
    # The scenes' inertia per unit mass (m^2), principal moments along the link's x, y, z.
    inertia_body: list = bounded([0.00025, 0.0005, 0.0075], gt=0.0, help="scene: body inertia / mass (m^2)")
    inertia_coxa: list = bounded([0.00113, 0.00347, 0.00547], gt=0.0, help="scene: coxa inertia / mass (m^2)")
    inertia_segment: list = bounded(
        [0.00067, 0.00673, 0.01387], gt=0.0, help="scene: femur and tibia inertia / mass (m^2)")
    # Joints and servos.
    joint_range_deg: float = bounded(90.0, gt=0.0, le=180.0, help="revolute targets' span +- (deg)")
    joint_limit_deg: float = bounded(
        180.0, gt=0.0, le=180.0,
        help="scene: revolute joints' own range +- (deg); the scenes' span 2 pi leaves them free")
    max_torque: float = bounded(2.5, gt=0.0, help="revolute servo cap (N m)")
    max_velocity: float = bounded(6.28319, gt=0.0, help="revolute servo velocity cap (rad/s)")
    max_force: float = bounded(50.0, gt=0.0, help="prismatic servo cap (N)")
    max_extension_velocity: float = bounded(10.0, gt=0.0, help="prismatic servo velocity cap (m/s)")
    stroke: float = bounded(0.075, ge=0.0, help="prismatic stroke = leg growth (m)")
    friction: float = bounded(1.0, ge=0.0, help="sliding friction coefficient of the robot")
    grows: str = bounded("leg_length", choices=["leg_length", "range_of_motion", "torque"],
                         help="what the growth stage develops (the other two stay at their final value)")
    range_start_fraction: float = bounded(
        0.25, gt=0.0, le=1.0, help="grows=range_of_motion: revolute range at stage 0, as a fraction of the final")
    torque_start_fraction: float = bounded(
        0.25, gt=0.0, le=1.0, help="grows=torque: revolute servo cap at stage 0, as a fraction of the final")

    def check(self, prefix: str) -> None:
        if self.legs % 2:
            raise ConfigError(f"{prefix}.legs={self.legs}: must be even (legs stand in left/right pairs)")
        for key in ("body_size", "head_size", "inertia_body", "inertia_coxa", "inertia_segment"):
            if len(getattr(self, key)) != 3:
                raise ConfigError(f"{prefix}.{key}={getattr(self, key)}: needs 3 numbers (x, y, z)")
        if self.layout == "scene" and self.pair_x and len(self.pair_x) != self.legs // 2:
            raise ConfigError(
                f"{prefix}.pair_x={self.pair_x}: needs one x per leg pair ({self.legs // 2} for legs={self.legs})")

    def pairs(self) -> list[float]:
        """x of each pair's swing axes in the scene frame, front to back."""
        if self.pair_x:
            return [float(x) for x in self.pair_x]
        n = self.legs // 2
        return SCENE_PAIRS.get(self.legs, [0.145 - i * DEFAULT_PAIR_SPACING for i in range(n)])

    @property
    def scene_inertia(self) -> bool:
        """Whether links carry the scenes' inertia (else solid boxes')."""
        return self.inertia == "scene" or (self.inertia == "auto" and self.layout == "scene")
