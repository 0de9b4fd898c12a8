# @package _global_
# A reduced design that finishes in <= 45 minutes on a 2-core machine with MuJoCo
# (docs/study.md has the arithmetic): quadruped only, reference vs growth until 20 and 60,
# 10 seeds, 100 generations = 30 runs x 50 x 100 = 150,000 episodes.
#
#   python -m morphdev -m +experiment=paper_small hydra/launcher=joblib
#   python -m morphdev.analyze multirun/<date>/<time> --out docs/results/paper_small
#
# Same learner, body and episode as the paper; only the design is smaller. One core per
# job (evaluator.workers: 1); joblib runs one job per core.
defaults:
  - override /growth: linear
  - override /evaluator: auto   # MuJoCo: batched (mujoco.rollout) on workers threads

generations: 100
evaluator:
  workers: 1   # one core per job; jobs x workers <= cores (docs/study.md)
record:
  every: 50   # a rerun recording of the best every 50 generations (+ the last), ~90 KB each

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      morph: quadruped
      growth.until: 0,20,60
      seed: range(10)
