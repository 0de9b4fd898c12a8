# The paper's leg growth: stage(g) = min(g / until, 1); until = 0 is the reference.
name: linear
until: 60
