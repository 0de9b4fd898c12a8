"""morphdev's Hydra config tree (a package so that an installed wheel finds it)."""
