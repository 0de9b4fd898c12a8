"""Settings of the DART backend (the schema of ``sim=dart``); see docs/backends.md, "DART"."""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.body import INERTIA_CHOICES
from morphdev.config import bounded


@dataclass
class DartConfig:
    """DART servo law and collision detector.

    Every joint is a DART SERVO actuator (a velocity constraint met with at most the joint's
    ``max_effort``); the position loop that sets its velocity runs each physics step:

    - ``servo="vrep"`` (default), the authors' V-REP servo on every joint: commanded
      velocity ``clip(servo_p * (target - q) / physics_dt, +-Joint.max_velocity)``;
    - ``servo="pd"``, the earlier servo: ``servo_gain * (target - q)`` on the controlled
      joints and ``growth_gain * (extension - q)`` on the growth joints, no velocity cap.

    The contact solver is DART's default (Dantzig boxed LCP, PGS as its fallback): PGS alone
    blew up within seconds on these servo-driven legs (docs/backends.md).
    """

    collision_detector: str = bounded(
        "ode", choices=["ode", "fcl", "bullet", "dart"],
        help="contact generation; ode measured fastest here (docs/backends.md)",
    )
    servo: str = bounded(
        "vrep", choices=["vrep", "pd"],
        help="vrep: the authors' V-REP servo (P per step, velocity cap); pd: the earlier gain servo",
    )
    servo_p: float = bounded(
        0.1, gt=0.0, le=1.0, help="servo=vrep: V-REP's P, the fraction of the error commanded per physics step",
    )
    # DART steps the scenes' moments as they are; balanced gives them as MuJoCo's compiler would.
    inertia: str = bounded(
        "auto", choices=INERTIA_CHOICES,
        help="moments breaking the triangle inequality: auto/given: as the body gives them; balanced: their mean "
             "(MuJoCo's compiler rule)",
    )
    servo_gain: float = bounded(
        20.0, gt=0.0, help="servo=pd: revolute servo, commanded velocity per unit of position error (1/s)",
    )
    growth_gain: float = bounded(
        20.0, gt=0.0, help="servo=pd: prismatic (growth) servo, commanded velocity per metre of error (1/s)",
    )
