# Persistent worker processes (any engine), each rebuilding its simulator from plain data.
defaults:
  - /schema/evaluator/pool@_here_   # every key, its default and range: the schema
  - _self_
