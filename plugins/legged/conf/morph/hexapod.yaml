# The authors' hexapod (docs/paper.md; every key: docs/morphology.md).
# layout: compact gives morphdev's earlier layout; inertia: box gives solid-box inertia.
defaults:
  - /schema/morph/legged@_here_   # every key, its default and range: the schema
  - _self_

legs: 6
body_size: [0.6, 0.15, 0.01]
body_mass: 4.0
body_center_x: -0.15
pair_x: [0.145, -0.145, -0.445]
