# CMA-ES (pycma) over a torch MLP policy; see docs/learners.md.
name: cmaes
population: 50          # candidates per generation (the paper's population)
sigma: 0.5              # initial step size in parameter units
hidden: [16]            # hidden layer widths; [] for a linear policy
activation: tanh        # tanh | relu | sigmoid (hidden layers; outputs are always sigmoid)
features: inputs        # inputs: [2 sin(k), bias]; harmonics: those plus sin/cos(h w k), h = 1..harmonics
harmonics: 3
feature_frequency: 1.0  # w, rad per control step
init: torch             # start mean: torch's default init (seeded) | zeros
diagonal: false         # separable CMA-ES (diagonal covariance)
blas_threads: 1         # OpenBLAS threads for pycma's ask/tell (1: measured fastest here); 0: numpy's default
device: cpu             # torch device of the batched forward: cpu | cuda | cuda:1 ...
dtype: float64          # float64 | float32
seed: null              # null: the run's seed
