# Persistent worker processes (any engine), each rebuilding its simulator from plain data.
name: pool
workers: 0   # worker processes; 0: all cores given to this process
start_method: spawn   # spawn | forkserver (never fork: engines and fork do not mix)
timeout: 600.0   # seconds a worker may take for its slice before it is restarted
start_timeout: 180.0   # seconds a worker may take to build its simulator
retries: 1   # restarts of a dead worker (same slice) before the run fails
