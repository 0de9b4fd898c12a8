# The paper's leg growth: stage(g) = min(g / until, 1); until = 0 is the reference.
defaults:
  - /schema/growth/linear@_here_   # every key, its default and range: the schema
  - _self_
