"""morphdev plugin: cmaes (being written)."""
