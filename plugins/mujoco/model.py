"""A compiled MuJoCo model and the per-body settings written into it in place.

One compiled model serves every body of the same structure (``Body.structure_key`` without
the joints' limits and caps, :data:`SETTABLE`): :func:`pose` writes what differs between
such bodies into the model, giving the fields a fresh compile of that body would have,
bit for bit (tested field by field):

- the joints' ranges, target ranges and servo caps (``jnt_range``, ``actuator_ctrlrange``,
  and ``jnt_actfrcrange`` for the V-REP servo or ``actuator_forcerange`` for ``pd``): the
  compiler copies them from the spec and derives nothing from them;
- the start height: the compiler places the root body at it (``body_pos``, ``qpos0``,
  ``qpos_spring``) and evaluates the model's constants at ``qpos0`` (``dof_invweight0``,
  ``body_invweight0``, ``dof_M0``, ``actuator_acc0``, ...), which the contact solver uses;
  ``mj_setConst`` recomputes those exactly as the compiler does. ``stat.center`` (where
  a viewer looks) is moved with the root; it differs from a fresh compile's, which boxes
  the whole robot, by millimetres and nothing in the physics reads it;
- the V-REP servo's gains, from the effective inertia at the body's own start pose
  (:func:`set_vrep_gains`), applied to the unit gains the spec compiled to;
- the start state ``initial_qpos`` / ``initial_ctrl`` every episode resets to.
"""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from morphdev.body import Body

from .config import MujocoConfig

#: Joint fields :func:`pose` writes into a compiled model (left out of its cache key).
SETTABLE = ("lower", "upper", "target_lower", "target_upper", "max_effort")


@dataclass
class Compiled:
    """A compiled body, the indices the simulator needs, and the body it is posed for.

    The model is shared by every body of one structure: its per-body fields, and
    ``initial_qpos`` / ``initial_ctrl``, are those of ``posed`` (the last body given to
    :func:`pose`), so use it before asking the simulator for another body.
    """

    model: mujoco.MjModel
    root_qpos: int  # qpos address of the free joint (x, y, z, qw, qx, qy, qz)
    control_qpos: np.ndarray  # qpos addresses of the controlled joints, controller order
    growth_qpos: np.ndarray  # qpos addresses of the growth joints
    n_controls: int  # the first n_controls actuators are the controller's
    link_bodies: np.ndarray  # MuJoCo body id of each link, link order
    link_geoms: np.ndarray  # geom id of each link's box, link order
    front_site: int
    joint_ids: np.ndarray  # MuJoCo joint id of each servoed joint, actuator order
    unit_gainprm: np.ndarray  # the actuators' parameters as compiled, before set_vrep_gains
    unit_biasprm: np.ndarray
    unit_forcerange: np.ndarray
    compiled_height: float  # the start height the model was compiled at
    compiled_center: np.ndarray  # its stat.center then
    scratch: mujoco.MjData  # for mj_setConst and the gains' inertia, never an episode's
    initial_qpos: np.ndarray | None = None  # the start pose (root raised, growth joints extended)
    initial_ctrl: np.ndarray | None = None  # controlled targets 0, growth targets = their setpoints
    gains: np.ndarray | None = None  # V-REP servo: k of each servoed joint at the start pose
    posed: tuple | None = None  # body.key() of the body the model holds


def set_vrep_gains(model: mujoco.MjModel, qpos: np.ndarray, n_joints: int, stiffness: np.ndarray,
                   data: mujoco.MjData | None = None) -> np.ndarray:
    """Scale the V-REP servo of each joint by k = stiffness * I / dt, in place; return the k's.

    I is the joint's effective inertia at ``qpos`` (1 / the diagonal of M^-1 at its dof):
    how much of the robot moves with it, so a hip carrying the body gets a stiffer motor
    than a free lower leg, as a velocity constraint would be stiff for both. ``data`` is a
    scratch MjData of ``model`` (a new one if None); its state is overwritten.
    """
    d = mujoco.MjData(model) if data is None else data
    d.qpos[:] = qpos
    mujoco.mj_fwdPosition(model, d)
    gains = np.empty(n_joints)
    unit = np.zeros((1, model.nv))
    inv = np.zeros((1, model.nv))
    for a in range(n_joints):
        dof = model.jnt_dofadr[model.actuator_trnid[a, 0]]
        unit[:] = 0.0
        unit[0, dof] = 1.0
        mujoco.mj_solveM(model, d, inv, unit)
        k = stiffness[a] / (inv[0, dof] * model.opt.timestep)
        gains[a] = k
        model.actuator_gainprm[a, 0] *= k
        model.actuator_biasprm[a, 1] *= k
        model.actuator_forcerange[a] *= k
        model.actuator_biasprm[n_joints + a, 2] *= k
    return gains


def pose(c: Compiled, body: Body, config: MujocoConfig) -> None:
    """Write ``body``'s limits, caps, start height, servo gains and start state into ``c``.

    ``body`` must have ``c``'s structure (``body.structure_key(*SETTABLE)``).
    """
    m = c.model
    joints = body.controlled + body.growth_joints  # actuator order
    n = len(joints)
    m.jnt_range[c.joint_ids] = [(j.lower, j.upper) for j in joints]
    m.actuator_ctrlrange[:n] = [j.target_range for j in joints]
    effort = np.array([j.max_effort for j in joints], dtype=float)
    m.actuator_gainprm[:] = c.unit_gainprm
    m.actuator_biasprm[:] = c.unit_biasprm
    m.actuator_forcerange[:] = c.unit_forcerange
    if config.servo == "vrep":
        m.jnt_actfrcrange[c.joint_ids, 0], m.jnt_actfrcrange[c.joint_ids, 1] = -effort, effort
    else:
        m.actuator_forcerange[:n, 0], m.actuator_forcerange[:n, 1] = -effort, effort

    root_body = c.link_bodies[0]
    z = c.root_qpos + 2
    m.body_pos[root_body, 2] = m.qpos0[z] = m.qpos_spring[z] = body.start_height
    mujoco.mj_setConst(m, c.scratch)
    m.stat.center = c.compiled_center + [0.0, 0.0, body.start_height - c.compiled_height]

    qpos = m.qpos0.copy()
    qpos[c.root_qpos : c.root_qpos + 7] = [0.0, 0.0, body.start_height, 1.0, 0.0, 0.0, 0.0]
    qpos[c.growth_qpos] = body.growth_setpoints
    ctrl = np.zeros(m.nu)
    ctrl[body.n_controls : n] = body.growth_setpoints
    c.gains = None
    if config.servo == "vrep":
        stiffness = np.r_[np.full(body.n_controls, config.vrep_stiffness),
                          np.full(len(body.growth_joints), config.vrep_growth_stiffness)]
        c.gains = set_vrep_gains(m, qpos, n, stiffness, c.scratch)
    c.initial_qpos, c.initial_ctrl, c.posed = qpos, ctrl, body.key()
