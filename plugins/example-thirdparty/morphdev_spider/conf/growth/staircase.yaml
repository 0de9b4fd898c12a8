# Staircase growth (morphdev-spider): `steps` equal jumps of the stage, full at `until`.
# The schema StaircaseConfig (registered as growth `staircase`) holds every key and its
# default; this option sets none apart from them.
defaults:
  - /schema/growth/staircase@_here_
  - _self_
