"""morphdev plugin: pybullet (being written)."""
