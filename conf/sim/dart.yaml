# DART backend (dartpy 6.20): see docs/backends.md, "DART".
name: dart
# Contact generation: ode, fcl, bullet or dart. ode measured fastest (tied with fcl/bullet
# on the octopod, ~2x faster than dart's own) and repeats bitwise here.
collision_detector: ode
# Servo law. Every joint is a velocity servo whose effort is capped by its max_effort
# (2.5 N m revolute, 50 N prismatic); the commanded velocity, each physics step:
#   vrep: clip(servo_p * (target - q) / physics_dt, +-Joint.max_velocity)  (the authors' V-REP servo)
#   pd:   servo_gain * (target - q), growth joints growth_gain * (extension - q), no cap
servo: vrep
servo_p: 0.1        # V-REP's P: 0.1 of the error per 5 ms step = 20 /s
servo_gain: 20.0    # servo=pd, 1/s, revolute: a 45-degree step is 90 % reached in ~0.12 s
growth_gain: 20.0   # servo=pd, 1/s, prismatic growth joints held at body.extension
