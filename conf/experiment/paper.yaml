# @package _global_
# The paper's whole design: 3 morphologies x 7 growth settings x 30 seeds = 630 runs of
# 300 generations (PAPER-PROTOCOL.md). A sweep by itself (hydra.mode: MULTIRUN), so `-m`
# may be given or left out:
#
#   python -m morphdev -m +experiment=paper                          # one job after another
#   python -m morphdev -m +experiment=paper hydra/launcher=joblib    # one job per core
#   python -m morphdev -m +experiment=paper hydra/launcher=slurm     # SLURM array
#   python -m morphdev.analyze multirun/<date>/<time>                # figures, tests, report
#
# growth.until=0 is the reference (linear growth with until 0 is the full body from
# generation 0, the same as growth=none). Each job uses one core (evaluator.workers: 1) so
# that parallel jobs never oversubscribe the machine; see docs/study.md.
defaults:
  - override /growth: linear
  - override /evaluator: auto   # MuJoCo: batched (mujoco.rollout) on workers threads

generations: 300
evaluator:
  workers: 1   # one core per job; jobs x workers <= cores (docs/study.md)
record:
  every: 100   # a rerun recording of the best every 100 generations (+ the last), ~90 KB each

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      morph: quadruped,hexapod,octopod
      growth.until: 0,20,40,60,80,100,120
      seed: range(30)
