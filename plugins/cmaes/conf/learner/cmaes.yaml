# CMA-ES (pycma) over a torch MLP policy; see docs/learners.md.
defaults:
  - /schema/learner/cmaes@_here_   # every key, its default and range: the schema
  - _self_
