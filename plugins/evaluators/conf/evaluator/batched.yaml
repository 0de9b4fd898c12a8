# The whole population in one native multi-threaded engine call (MuJoCo: mujoco.rollout).
# Closed-loop controllers fall back to a step-wise path in this process.
defaults:
  - /schema/evaluator/batched@_here_   # every key, its default and range: the schema
  - _self_
