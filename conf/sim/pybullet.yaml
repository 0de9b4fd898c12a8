# The pybullet backend (pybullet 3.2.7, DIRECT mode): see docs/backends.md, "pybullet".
name: pybullet
# Position servos (POSITION_CONTROL), capped at each joint's max_effort (2.5 N m revolute,
# 50 N prismatic). pybullet's positionGain is the fraction of the error corrected per
# physics step, so it is derived from a time constant: positionGain = physics_dt / this
# (0.005 / 0.05 = 0.1). A 45-degree step is 90 % reached in ~0.12 s (the cap binds).
revolute_time_constant: 0.05     # s
prismatic_time_constant: 0.02    # s (positionGain 0.25): growth joints hold to ~1 um
velocity_gain: 1.0               # velocityGain: the servo also aims at zero velocity
# Contacts: robot-vs-ground only; pybullet multiplies the two frictions (ground x body).
ground_friction: 1.0
solver_iterations: 20            # pybullet: 50; 20 is ~2.8x faster, stance/gait within 0.1 mm
solver_residual_threshold: 1.0e-7  # pybullet's default; 1e-5 is ~1.7x faster, less converged
gravity: 9.81
max_speed: 100.0                 # root faster than this (m/s): the physics blew up
