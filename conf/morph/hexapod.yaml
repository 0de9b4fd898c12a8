# The paper's hexapod: 6 legs, body 0.60 x 0.15 x 0.01 m, 2 kg (see docs/morphology.md).
name: legged
legs: 6
body_size: [0.60, 0.15, 0.01]
body_mass: 2.0
pair_spacing: 0.29
segment_length: 0.05
segment_width: 0.025
segment_thickness: 0.005
segment_mass: 0.25
joint_range_deg: 90.0
max_torque: 2.5
max_force: 50.0
stroke: 0.075
friction: 1.0
start_clearance: 0.001
# What the growth stage develops: leg_length (the paper), range_of_motion or torque.
grows: leg_length
range_start_fraction: 0.25
torque_start_fraction: 0.25
