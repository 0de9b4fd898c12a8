# The direction and length of the front point's displacement; see docs/quality-diversity.md.
defaults:
  - /schema/learner/descriptor/displacement@_here_
  - _self_
