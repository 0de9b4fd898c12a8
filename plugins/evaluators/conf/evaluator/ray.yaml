# Ray actors, one simulator each (pip install 'morphdev[ray]').
defaults:
  - /schema/evaluator/ray@_here_   # every key, its default and range: the schema
  - _self_
