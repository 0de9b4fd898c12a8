# Staircase growth (morphdev-spider): `steps` equal jumps of the stage, full at `until`.
name: staircase
until: 60
steps: 3
