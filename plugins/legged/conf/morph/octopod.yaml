# The authors' octopod (docs/paper.md; every key: docs/morphology.md).
# layout: compact gives morphdev's earlier layout; inertia: box gives solid-box inertia.
defaults:
  - /schema/morph/legged@_here_   # every key, its default and range: the schema
  - _self_

legs: 8
body_size: [0.9, 0.15, 0.01]
body_mass: 6.0
body_center_x: -0.3
pair_x: [0.145, -0.145, -0.435, -0.725]
