"""morphdev plugin: mujoco (being written)."""
