# Development evolved per individual without ontogeny: each genome's own stage per growth
# joint (legged: one leg length per leg), the body fixed within the episode.
defaults:
  - /schema/development/evolved@_here_
  - _self_
per_joint: true
lifetime: false
