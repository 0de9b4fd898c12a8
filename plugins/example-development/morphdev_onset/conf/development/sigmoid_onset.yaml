# A sigmoid lifetime development whose onset each genome evolves (plugin morphdev-onset).
defaults:
  - /schema/development/sigmoid_onset@_here_
  - _self_
