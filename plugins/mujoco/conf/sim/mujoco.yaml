# The MuJoCo backend (mujoco-core); every key is documented in docs/backends.md ("MuJoCo").
defaults:
  - /schema/sim/mujoco@_here_   # every key, its default and range: the schema
  - _self_
