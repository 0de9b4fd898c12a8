# Smooth growth: stage 0.5 at generation `center`, logistic scale `width` (generations);
# rescaled to be exactly 0 at generation 0 and exactly 1 from generation 2 * center on.
name: sigmoid
center: 60.0
width: 10.0
