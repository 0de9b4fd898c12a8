"""morphdev plugin: multineat (being written)."""
