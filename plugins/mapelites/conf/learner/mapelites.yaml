# MAP-Elites (pyribs) over cmaes's torch MLP policy; see docs/quality-diversity.md.
defaults:
  - /schema/learner/mapelites@_here_   # every key, its default and range: the schema
  - descriptor: duty_factor            # learner/descriptor=displacement picks another
  - _self_
