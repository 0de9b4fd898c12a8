# NEAT on neat-python 2.0.0; defaults are the authors' MultiNEAT settings as far as
# neat-python expresses them (docs/learners.md has the mapping table).
defaults:
  - /schema/learner/neat@_here_   # every key, its default and range: the schema
  - _self_
