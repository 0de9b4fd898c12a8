# The pybullet backend (pybullet 3.2.7, DIRECT mode): see docs/backends.md, "pybullet".
name: pybullet
# Servo law. vrep: the authors' V-REP servo on every joint, each physics step commanded
# velocity = clip(servo_p * (target - q) / physics_dt, +-Joint.max_velocity), reached with
# at most Joint.max_effort (pybullet's POSITION_CONTROL with positionGain = servo_p,
# velocityGain 1, maxVelocity = the joint's cap). pd: the earlier servo (keys below).
servo: vrep
servo_p: 0.1                     # V-REP's P: 0.1 of the error per 5 ms step = 20 /s
# servo=pd only: no velocity cap; positionGain = physics_dt / time constant
# (0.005 / 0.05 = 0.1), velocityGain = velocity_gain.
revolute_time_constant: 0.05     # s
prismatic_time_constant: 0.02    # s (positionGain 0.25): growth joints hold to ~1 um
velocity_gain: 1.0               # velocityGain: the servo also aims at zero velocity
# Contacts: robot-vs-ground only; pybullet multiplies the two frictions (ground x body).
ground_friction: 1.0
solver_iterations: 20            # pybullet: 50; 20 is ~2.8x faster, stance/gait within 0.1 mm
solver_residual_threshold: 1.0e-7  # pybullet's default; 1e-5 is ~1.7x faster, less converged
gravity: 9.81
max_speed: 100.0                 # root faster than this (m/s): the physics blew up
