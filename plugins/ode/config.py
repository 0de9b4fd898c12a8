"""Settings of the ODE backend (the schema of ``sim=ode``); see docs/backends.md, "ODE".

The defaults are V-REP's ODE as the authors' scenes ran it: world ERP 0.6 and CFM 1e-5, ``dWorldQuickStep`` with
100 iterations, a contact surface layer of 0.2 mm, soft-ERP/soft-CFM/Approx1 contacts with
soft ERP 0.2 and soft CFM 0, at most 4 contacts per box-floor pair, no joint limits, and
V-REP's servo as ODE's own velocity motor. The physics step is ``episode.physics_dt``.
"""
from __future__ import annotations

from dataclasses import dataclass

from morphdev.body import INERTIA_CHOICES
from morphdev.config import bounded


@dataclass
class OdeConfig:
    """World, solver, contact and servo settings of ODE 0.16 (``libode``, double precision).

    Servo (every physics step, on every joint, revolute and prismatic): ODE's joint motor gets
    the velocity ``dParamVel = clip(servo_p * (target - q) / physics_dt, +-Joint.max_velocity)``
    and the force cap ``dParamFMax = Joint.max_effort``: V-REP's position controller, whose
    motor is ODE's own (``servo="vrep"``, the only law this backend runs).
    """

    servo: str = bounded(
        "vrep", choices=["vrep"],
        help="vrep: the authors' V-REP servo, ODE's velocity motor driven by clip(P e / dt, +-v_max)",
    )
    servo_p: float = bounded(
        0.1, gt=0.0, le=1.0, help="V-REP's P, the fraction of the error commanded per physics step",
    )
    solver: str = bounded(
        "quickstep", choices=["quickstep", "step"],
        help="quickstep: dWorldQuickStep, iterative (V-REP's); step: dWorldStep, the exact big-matrix solver",
    )
    iterations: int = bounded(100, ge=1, help="solver=quickstep: dWorldSetQuickStepNumIterations (V-REP: 100)")
    over_relaxation: float = bounded(
        1.3, gt=0.0, lt=2.0, help="solver=quickstep: dWorldSetQuickStepW, the SOR factor (ODE's default 1.3)",
    )
    erp: float = bounded(0.6, ge=0.0, le=1.0, help="the world's ERP, dWorldSetERP (V-REP: 0.6)")
    cfm: float = bounded(1e-5, ge=0.0, help="the world's CFM, dWorldSetCFM (V-REP: 1e-5); joint motors inherit it")
    gravity: float = bounded(9.81, ge=0.0, help="gravity (m/s^2, pointing -z)")
    contact_surface_layer: float = bounded(
        0.0002, ge=0.0, help="dWorldSetContactSurfaceLayer (m): penetration left uncorrected (V-REP: 0.2 mm)",
    )
    # ODE steps the scenes' moments as they are; balanced gives them as MuJoCo's compiler
    # would (each offending link their mean), to measure what that costs on the authors' engine.
    inertia: str = bounded(
        "auto", choices=INERTIA_CHOICES,
        help="moments breaking the triangle inequality: auto/given: as the body gives them; balanced: their mean "
             "(MuJoCo's compiler rule)",
    )
    max_angular_speed: float = bounded(
        0.0, ge=0.0,
        help="dWorldSetMaxAngularSpeed (rad/s) on every link; 0: none (CoppeliaSim's ODE plugin sets 200)",
    )
    contact_erp: float = bounded(0.2, ge=0.0, le=1.0, help="contacts' soft ERP (dContactSoftERP; V-REP: 0.2)")
    contact_cfm: float = bounded(0.0, ge=0.0, help="contacts' soft CFM (dContactSoftCFM; V-REP: 0)")
    contact_approx1: bool = bounded(
        True, help="dContactApprox1: the friction pyramid scaled by the normal force (false: capped at mu newtons)",
    )
    max_contacts: int = bounded(4, ge=1, le=16, help="contact points per link-floor pair (box-plane gives at most 4)")
    ground_friction: float = bounded(
        1.0, ge=0.0, help="the floor's friction; a contact's mu is this times the robot's (body.friction)",
    )
    joint_limits: bool = bounded(
        False,
        help="false: no stops (the scenes' joints span 2 pi); true: the body's ranges as ODE stops (hinges within +-pi)",
    )
    max_speed: float = bounded(100.0, gt=0.0, help="a root faster than this (m/s) marks the episode unstable")
    seed: int = bounded(0, ge=0, help="dRandSetSeed before every episode (QuickStep reorders its rows at random)")
