"""morphdev plugin: analysis (being written)."""
