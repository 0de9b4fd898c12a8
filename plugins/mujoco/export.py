"""The model the MuJoCo backend simulates for a body, as a standalone MJCF file.

The file compiles to the backend's model bit for bit (tested field by field):

- the spec is :func:`~.compile.build_spec`'s, and what :func:`~.compile.compile_body` then
  writes into the compiled model (:func:`~.model.pose`: the V-REP servo's per-joint gains,
  from the effective inertia at the start pose) is copied back into it with
  ``MjSpec.copy_back``, so the actuators carry the gains the episodes use, not the unit gains
  the spec was built with;
- it is saved as written (``compiler.savecompiled = false``), which saves every number
  exactly; the default, the compiled values, prints six significant digits and the reloaded
  model would step differently;
- a keyframe ``start`` holds the start state every episode resets to (root at the start
  height, each growth joint extended to its own setpoint, ``body.setpoint(joint)``, and its
  target there, controlled targets 0);
- custom numerics ``control_steps``, ``substeps`` and ``controls`` give the episode's
  timing, so a program can run the framework's episode from the file alone (the comment at
  the top of the file says how).
"""
from __future__ import annotations

import mujoco

from morphdev.body import Body
from morphdev.episode import EpisodeConfig

from .compile import build_spec, compile_body
from .config import MujocoConfig


def _comment(body: Body, config: MujocoConfig, episode: EpisodeConfig, source: str | None) -> str:
    controlled = ", ".join(j.name for j in body.controlled)
    growth = ", ".join(f"{j.name} {body.setpoint(j)!r}" for j in body.growth_joints) or "none"
    lines = [
        f"morphdev export: {body.name} at stage {body.stage:g}, servo={config.servo}, MuJoCo {mujoco.__version__}"
        + (f", from: {source}" if source else "") + ".",
        'Start state: keyframe "start" (mujoco.mj_resetDataKeyframe(m, d, 0)).',
        f"Actuators: first the {body.n_controls} controlled joints' targets (rad): {controlled};",
        f"then the growth joints, ctrl held at each one's setpoint (m): {growth}"
        + ("; then one damping actuator per joint (ctrl unused)." if config.servo == "vrep" else "."),
        f"Episode: {episode.control_steps} control steps; each holds its targets in ctrl[:{body.n_controls}] "
        f"for {episode.substeps} steps of {episode.physics_dt!r} s (custom numerics control_steps, substeps, controls).",
        f'Fitness point: site "front"; head_x fitness = {body.front_x0!r} + its x displacement (m).',
    ]
    # An XML comment may not contain "--".
    return "\n" + "\n".join(lines).replace("--", "- -") + "\n"


def to_mjcf(body: Body, config: MujocoConfig, episode: EpisodeConfig, source: str | None = None) -> str:
    """The MJCF text of ``body`` as the backend simulates it (module docstring).

    ``source``, e.g. the command that asked for the file, is named in its comment.
    """
    spec = build_spec(body, config, episode.physics_dt)
    compiled = compile_body(body, config, episode.physics_dt, spec=spec)
    spec.copy_back(compiled.model)
    spec.add_key(name="start", qpos=compiled.initial_qpos.tolist(), ctrl=compiled.initial_ctrl.tolist())
    for name, value in (("control_steps", episode.control_steps), ("substeps", episode.substeps),
                        ("controls", body.n_controls)):
        spec.add_numeric(name=name, data=[float(value)])
    spec.comment = _comment(body, config, episode, source)
    spec.compiler.savecompiled = False
    return spec.to_xml()
