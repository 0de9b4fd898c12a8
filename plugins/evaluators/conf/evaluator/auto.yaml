# The default: batched for engines with a native batch (MuJoCo), else a process pool
# (pybullet, DART); serial on a single core. workers: 0 = all cores given to the process.
defaults:
  - /schema/evaluator/auto@_here_   # every key, its default and range: the schema
  - _self_
