# Delayed linear growth: stage 0 up to generation `start`, 1 from `until` on, linear between.
defaults:
  - /schema/growth/onset@_here_   # every key, its default and range: the schema
  - _self_
