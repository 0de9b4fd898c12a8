# The authors' hexapod (spec AUTHORS-SCENES.md; every key: docs/morphology.md).
# layout: compact gives morphdev's earlier layout; inertia: box gives solid-box inertia.
name: legged
legs: 6
layout: scene
inertia: auto
body_size: [0.6, 0.15, 0.01]
body_mass: 4.0
body_center_x: -0.15
pair_x: [0.145, -0.145, -0.445]
head_x: 0.16
head_size: [0.02, 0.02, 0.01]
head_mass: 0.00314
hip_y: 0.086
hip_drop: 0.001
coxa_reach: 0.073
coxa_center: 0.0365
femur_offset: 0.018
femur_above: 0.0125
segment_length: 0.05
segment_width: 0.02
segment_thickness: 0.005
segment_mass: 0.25
start_clearance: 0.0005
inertia_body: [0.00025, 0.0005, 0.0075]
inertia_coxa: [0.00113, 0.00347, 0.00547]
inertia_segment: [0.00067, 0.00673, 0.01387]
joint_range_deg: 90.0
joint_limit_deg: 180.0
max_torque: 2.5
max_velocity: 6.28319
max_force: 50.0
max_extension_velocity: 10.0
stroke: 0.075
friction: 1.0
grows: leg_length
range_start_fraction: 0.25
torque_start_fraction: 0.25
