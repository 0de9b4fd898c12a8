"""The MuJoCo backend's settings (``sim=mujoco``); imports no engine.

Gains and contact settings were measured on the paper's robots (docs/backends.md, "MuJoCo").
"""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.body import INERTIA_CHOICES
from morphdev.config import ConfigError, bounded

INTEGRATORS = ("euler", "implicit", "implicitfast", "rk4", "discrete")
BATCH_PATHS = ("rollout", "batch", "python")
SERVOS = ("vrep", "pd")
#: The files the backend exports (format -> file suffix): ``python -m morphdev.export``.
EXPORT_FORMATS = {"mjcf": ".xml"}


@dataclass
class MujocoConfig:
    """Servo gains, integrator, contact and batching settings of the MuJoCo backend."""

    # vrep: the authors' V-REP velocity servo v = clip(servo_p * e / dt, +-max_velocity), at
    # most max_effort (compile.py says how MuJoCo builds it); pd: a position servo (kp, kv).
    servo: str = bounded("vrep", choices=SERVOS, help="joint servo law: vrep (the authors') or pd")
    servo_p: float = bounded(0.1, gt=0.0, le=1.0, help="vrep: V-REP's P, the error fraction corrected per physics step")
    vrep_stiffness: float = bounded(
        3.0, gt=0.0, help="vrep: revolute motor gain as a multiple of the joint's inertia / dt (more: less sag, more chatter at the cap)")
    vrep_growth_stiffness: float = bounded(
        10.0, gt=0.0, help="vrep: prismatic (growth) motor gain as a multiple of the joint's inertia / dt")
    # Revolute position servos (the learner's joints); force capped at the joint's max_effort.
    revolute_kp: float = bounded(5.0, ge=0.0, help="revolute servo stiffness (N m / rad)")
    revolute_kv: float = bounded(0.2, ge=0.0, help="revolute servo damping (N m s / rad)")
    revolute_armature: float = bounded(0.0, ge=0.0, help="revolute joint armature (kg m^2)")
    # Prismatic (growth) servos hold the leg extension under the robot's weight.
    prismatic_kp: float = bounded(20000.0, ge=0.0, help="prismatic servo stiffness (N / m)")
    prismatic_kv: float = bounded(100.0, ge=0.0, help="prismatic servo damping (N s / m)")
    prismatic_armature: float = bounded(0.0, ge=0.0, help="prismatic joint armature (kg)")
    # Moments that break the triangle inequality (the authors' scenes'): MuJoCo's compiler
    # refuses them, so auto/balanced give such a link their mean on every axis
    # (compiler.balanceinertia); given writes the body's own into the compiled model, which
    # MuJoCo's runtime steps as ODE, pybullet and DART do (docs/backends.md, "How the body is compiled").
    inertia: str = bounded(
        "auto", choices=INERTIA_CHOICES,
        help="moments breaking the triangle inequality: auto/balanced: their mean (the compiler's); given: as the body gives them")
    limit_timeconst: float = bounded(
        0.01, gt=0.0, help="joint-limit solref time constant (s); MuJoCo's default is 0.02, its floor 2 physics steps")
    integrator: str = bounded("discrete", choices=INTEGRATORS, help="MuJoCo integrator")
    solver_iterations: int = bounded(100, ge=1, help="constraint solver iterations")
    # Contacts (robot vs ground only): soft-contact time constant and damping ratio (solref).
    contact_timeconst: float = bounded(0.02, gt=0.0, help="contact solref time constant (s)")
    contact_dampratio: float = bounded(1.0, gt=0.0, help="contact solref damping ratio")
    cone: str = bounded("pyramidal", choices=("pyramidal", "elliptic"), help="friction cone")
    # Which native path simulate_batch uses (all give bitwise identical results).
    batch_path: str = bounded("rollout", choices=BATCH_PATHS, help="mujoco.rollout, mujoco.batch or a Python loop")
    # A root higher than this above the ground (m) means the physics blew up.
    max_height: float = bounded(2.0, gt=0.0, help="root height that counts as flying away (m)")

    def check(self, prefix: str) -> None:
        if self.revolute_kp == 0.0 and self.revolute_kv == 0.0:
            raise ConfigError(f"{prefix}.revolute_kp=0 and revolute_kv=0: the servo would do nothing")
