"""The pybullet backend's settings (``conf/sim/pybullet.yaml``)."""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.config import bounded


@dataclass
class PybulletConfig:
    """Servo gains, contact and solver settings of the pybullet backend.

    pybullet's position servo is a velocity constraint: each physics step it asks for the
    joint velocity ``positionGain * error / dt + velocityGain * (0 - velocity)``, with the
    impulse capped by the joint's ``max_effort``. ``positionGain`` is therefore a fraction of
    the error corrected per step and depends on the timestep; we configure a time constant
    instead and derive ``positionGain = physics_dt / time_constant`` so that changing
    ``episode.physics_dt`` keeps the servo's response.
    """

    revolute_time_constant: float = bounded(
        0.05, gt=0.0, help="revolute servo time constant (s); positionGain = physics_dt / this"
    )
    prismatic_time_constant: float = bounded(
        0.02, gt=0.0, help="prismatic (growth) servo time constant (s)"
    )
    velocity_gain: float = bounded(1.0, ge=0.0, le=1.0, help="servo velocityGain (damping fraction)")
    ground_friction: float = bounded(
        1.0, ge=0.0, help="ground lateral friction; pybullet multiplies it with the robot's"
    )
    solver_iterations: int = bounded(
        20, ge=1, help="numSolverIterations; pybullet defaults to 50, 20 is ~2.8x faster with the same stance"
    )
    solver_residual_threshold: float = bounded(
        1e-7, gt=0.0, help="solverResidualThreshold: the solver stops early below it (pybullet's default)"
    )
    gravity: float = bounded(9.81, ge=0.0, help="gravity (m/s^2, pointing -z)")
    max_speed: float = bounded(
        100.0, gt=0.0, help="a root faster than this (m/s) marks the episode unstable"
    )
