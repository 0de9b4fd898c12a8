# Development evolved per individual: each genome's start and end stages are genes, evolved
# with its controller (per_joint: one pair per growth joint; lifetime=false: one stage).
defaults:
  - /schema/development/evolved@_here_
  - _self_
