# @package _global_
# The second study: does development within the lifetime, fixed or evolved, help the
# paper's quadruped learn to walk, and is evolved development assimilated? On the paper's
# setup (the authors' robots, V-REP servo, MultiNEAT with their parameters, head_x fitness),
# the conditions beside the paper's own two (its reference G = 0 and its schedule G = 60,
# `+experiment=paper growth.until=0,60`), each with no per-generation schedule
# (growth=constant: every lifetime left whole):
#
#   development=evolved_static     one evolved leg length per leg, fixed within the episode
#   development=evolved_per_joint  an evolved start and end length per leg, linear over the episode
#   development=lifetime           every individual's legs grow 0.10 -> 0.175 m within each episode
#
#   python -m morphdev -m +experiment=development_study hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python -m morphdev.analyze <sweep> <paper sweep or runs.csv> --analyzer conditions
#
# The paper preset's setup (conf/experiment/paper.yaml), its design replaced. A sweep by itself
# (hydra.mode: MULTIRUN). Each job uses one core (evaluator.workers: 1).
defaults:
  - override /growth: constant
  - override /learner: multineat
  - override /evaluator: auto   # MuJoCo: batched (mujoco.rollout) on workers threads

morph:
  layout: scene
sim:
  servo: vrep
  inertia: auto   # as its committed results ran (the paper preset now has given)
episode:
  fitness: head_x
  # No preroll, unlike the paper preset (episode.preroll_steps: 10): this study's committed
  # results (docs/results/development_study) and the paper conditions they are compared with
  # (fidelity run (a)) ran before the preset had it (and sim.inertia=given), so 0 keeps them
  # reproducible.
  preroll_steps: 0
generations: 300
evaluator:
  workers: 1   # one core per job; jobs x workers <= cores (docs/study.md)
record:
  every: 100   # a rerun recording of the best every 100 generations (+ the last)

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      morph: quadruped
      development: evolved_static,evolved_per_joint,lifetime
      seed: range(10)
