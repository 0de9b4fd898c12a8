# The reference ("no development"): full-length legs from generation 0.
defaults:
  - /schema/growth/none@_here_   # every key, its default and range: the schema
  - _self_
