# tracker=tensorboard: event files in the run directory (tensorboard --logdir <run or sweep dir>).
defaults:
  - /schema/tracker/tensorboard@_here_
  - _self_
