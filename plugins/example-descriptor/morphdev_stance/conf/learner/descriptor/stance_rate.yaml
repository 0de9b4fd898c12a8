defaults:
  - /schema/learner/descriptor/stance_rate@_here_
  - _self_
