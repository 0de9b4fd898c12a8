"""morphdev plugin: dart (being written)."""
