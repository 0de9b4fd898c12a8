# The fraction of the episode each foot touches the ground; see docs/quality-diversity.md.
defaults:
  - /schema/learner/descriptor/duty_factor@_here_
  - _self_
