# The authors' quadruped (docs/paper.md; every key: docs/morphology.md).
# layout: compact gives morphdev's earlier layout; inertia: box gives solid-box inertia.
defaults:
  - /schema/morph/legged@_here_   # every key, its default and range: the schema
  - _self_

pair_x: [0.145, -0.145]
