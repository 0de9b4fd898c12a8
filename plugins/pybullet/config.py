"""The pybullet backend's settings (the schema of ``sim=pybullet``)."""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.body import INERTIA_CHOICES
from morphdev.config import bounded


@dataclass
class PybulletConfig:
    """Servo law, contact and solver settings of the pybullet backend.

    pybullet's position servo is a velocity constraint: each physics step it asks for the
    joint velocity ``clip(positionGain * error / dt + velocityGain * (0 - velocity) + velocity,
    +-maxVelocity)``, reached with an impulse capped by the joint's ``max_effort``.

    ``servo="vrep"`` (the default) is the authors' V-REP servo: ``positionGain = servo_p``,
    ``velocityGain = 1`` and ``maxVelocity = Joint.max_velocity``, i.e. the commanded velocity
    is ``clip(servo_p * error / dt, +-max_velocity)`` on every joint, revolute and prismatic.

    ``servo="pd"`` is the earlier servo: no velocity cap, and ``positionGain`` derived from a
    time constant (``physics_dt / time_constant``) so that changing ``episode.physics_dt``
    keeps its response; ``revolute_time_constant``, ``prismatic_time_constant`` and
    ``velocity_gain`` apply to it only.
    """

    servo: str = bounded(
        "vrep", choices=["vrep", "pd"],
        help="vrep: the authors' V-REP servo (P per step, velocity cap); pd: the earlier time-constant servo",
    )
    servo_p: float = bounded(
        0.1, gt=0.0, le=1.0, help="servo=vrep: V-REP's P, the fraction of the error commanded per physics step"
    )
    revolute_time_constant: float = bounded(
        0.05, gt=0.0, help="servo=pd: revolute time constant (s); positionGain = physics_dt / this"
    )
    prismatic_time_constant: float = bounded(
        0.02, gt=0.0, help="servo=pd: prismatic (growth) time constant (s)"
    )
    velocity_gain: float = bounded(
        1.0, ge=0.0, le=1.0, help="servo=pd: velocityGain (damping fraction)"
    )
    # pybullet steps the scenes' moments as they are (set after loading, as the importer would
    # zero them); balanced gives them as MuJoCo's compiler would.
    inertia: str = bounded(
        "auto", choices=INERTIA_CHOICES,
        help="moments breaking the triangle inequality: auto/given: as the body gives them; balanced: their mean "
             "(MuJoCo's compiler rule)",
    )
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
