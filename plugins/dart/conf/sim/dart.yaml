# DART backend (dartpy 6.20): see docs/backends.md, "DART".
defaults:
  - /schema/sim/dart@_here_   # every key, its default and range: the schema
  - _self_
