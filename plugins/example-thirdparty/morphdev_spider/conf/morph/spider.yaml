# The spider (morphdev-spider): a square body with legs on all four edges, pointing outward.
name: spider
edge_legs: [1, 1, 2, 2]   # front, back, left, right
body_size: [0.30, 0.30, 0.01]
body_mass: 2.0
edge_spread: 0.5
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
