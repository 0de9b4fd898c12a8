# The pybullet backend (pybullet 3.2.7, DIRECT mode): see docs/backends.md, "pybullet".
defaults:
  - /schema/sim/pybullet@_here_   # every key, its default and range: the schema
  - _self_
