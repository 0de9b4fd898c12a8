"""morphdev plugin: evaluators (being written)."""
