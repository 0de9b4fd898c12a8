# One simulator in the main process, one episode after another.
defaults:
  - /schema/evaluator/serial@_here_   # every key, its default and range: the schema
  - _self_
