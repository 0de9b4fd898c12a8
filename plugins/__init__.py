"""morphdev's built-in plugins, one package each, registered through entry points."""
