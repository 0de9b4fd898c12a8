# DART backend (dartpy 6.20): see docs/backends.md, "DART".
name: dart
# Contact generation: ode, fcl, bullet or dart. ode measured fastest (tied with fcl/bullet
# on the octopod, ~2x faster than dart's own) and repeats bitwise here.
collision_detector: ode
# Velocity-servo position loops: commanded velocity = gain * (target - position), the
# effort capped by each joint's max_effort (2.5 N m revolute, 50 N prismatic).
servo_gain: 20.0    # 1/s, revolute: a 45-degree step is 90 % reached in ~0.12 s
growth_gain: 20.0   # 1/s, prismatic growth joints held at body.extension
