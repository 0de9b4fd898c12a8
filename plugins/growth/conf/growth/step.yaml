# All at once: stage 0 before generation `at`, the final morphology from `at` on.
defaults:
  - /schema/growth/step@_here_   # every key, its default and range: the schema
  - _self_
