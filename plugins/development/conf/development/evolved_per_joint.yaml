# Kriegman's minimal developmental model: each genome's own start and end stage per growth
# joint (legged: per leg), linear over the episode.
defaults:
  - /schema/development/evolved@_here_
  - _self_
per_joint: true
