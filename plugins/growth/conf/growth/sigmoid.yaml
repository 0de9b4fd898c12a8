# Smooth growth: stage 0.5 at generation `center`, logistic scale `width` (generations);
# rescaled to be exactly 0 at generation 0 and exactly 1 from generation 2 * center on.
defaults:
  - /schema/growth/sigmoid@_here_   # every key, its default and range: the schema
  - _self_
