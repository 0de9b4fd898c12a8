# The whole population in one native multi-threaded engine call (MuJoCo: mujoco.rollout).
# Closed-loop controllers fall back to a step-wise path in this process.
name: batched
workers: 0   # native threads; 0: all cores given to this process
