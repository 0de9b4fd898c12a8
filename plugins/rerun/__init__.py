"""morphdev plugin: rerun (being written)."""
