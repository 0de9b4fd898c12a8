# The spider (morphdev-spider): a square body with legs on all four edges, pointing outward.
# The schema SpiderConfig (registered as morphology `spider`) holds every key and its
# default; this option sets none apart from them (another would list only what differs,
# e.g. `edge_legs: [2, 2, 2, 2]`).
defaults:
  - /schema/morph/spider@_here_
  - _self_
