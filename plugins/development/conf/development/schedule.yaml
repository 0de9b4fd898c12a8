# The paper's development: every individual of generation g on the body at the growth
# schedule's stage s(g), fixed within the episode.
defaults:
  - /schema/development/schedule@_here_
  - _self_
