# The paper's learner: MultiNEAT 0.12 with the authors' parameters; see docs/learners.md.
# The learner applies the authors' whole table (plugins/multineat/authors.py) first; these keys
# (the same values) and params override it.
defaults:
  - /schema/learner/multineat@_here_   # every key, its default and range: the schema
  - _self_
