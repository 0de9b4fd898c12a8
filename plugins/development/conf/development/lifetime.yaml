# Development within the lifetime: every growth joint moves from start to end during each
# episode (stages; legged: leg 0.10 m + 0.075 m x stage). The growth schedule's stage moves
# the start towards the end over the generations (growth=constant leaves it).
defaults:
  - /schema/development/lifetime@_here_
  - _self_
