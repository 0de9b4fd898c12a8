"""morphdev plugin: neat (being written)."""
