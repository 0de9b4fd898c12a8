# The default: batched for engines with a native batch (MuJoCo), else a process pool
# (pybullet, DART); serial on a single core. workers: 0 = all cores given to the process.
name: auto
workers: 0
start_method: spawn
timeout: 600.0
start_timeout: 180.0
retries: 1
