"""Settings of the DART backend (``conf/sim/dart.yaml``); see docs/backends.md, "DART"."""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.config import bounded


@dataclass
class DartConfig:
    """DART servo gains and collision detector.

    The contact solver is DART's default (Dantzig boxed LCP, PGS as its fallback): PGS alone
    blew up within seconds on these servo-driven legs (docs/backends.md).
    """

    collision_detector: str = bounded(
        "ode", choices=["ode", "fcl", "bullet", "dart"],
        help="contact generation; ode measured fastest here (docs/backends.md)",
    )
    servo_gain: float = bounded(
        20.0, gt=0.0, help="revolute servo: commanded velocity per unit of position error (1/s)",
    )
    growth_gain: float = bounded(
        20.0, gt=0.0, help="prismatic (growth) servo: commanded velocity per metre of error (1/s)",
    )
