# The same stage at every generation (default 0): no per-generation schedule.
defaults:
  - /schema/growth/constant@_here_
  - _self_
