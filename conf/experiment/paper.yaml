# @package _global_
# The paper's setup, as close as morphdev gets to the authors' (docs/study.md lists what is
# left): the scenes' robots (morph.layout=scene), the V-REP servo (sim.servo=vrep), MultiNEAT
# with every one of the authors' parameters (learner=multineat) and the head's final x as
# the fitness (episode.fitness=head_x). The sweep is the paper's whole design:
# 3 morphologies x 7 growth settings x 30 seeds = 630 runs of 300 generations. A sweep by
# itself (hydra.mode: MULTIRUN), so `-m` may be given or left out:
#
#   python -m morphdev -m +experiment=paper                          # one job after another
#   python -m morphdev -m +experiment=paper hydra/launcher=joblib    # one job per core
#   python -m morphdev -m +experiment=paper hydra/launcher=slurm     # SLURM array
#   python -m morphdev.analyze multirun/<date>/<time>                # figures, tests, report
#
# Each episode starts as the authors' did, with 50 ms at zero targets (episode.preroll_steps),
# and every engine steps the scenes' moments of inertia as ODE does (sim.inertia=given).
# Any of these choices can be undone beside it (learner=neat, sim.servo=pd,
# morph.layout=compact, episode.fitness=forward, episode.preroll_steps=0, sim.inertia=auto),
# and a command-line sweep of a key replaces the preset's. growth.until=0 is the reference
# (linear growth with until 0 is the full body from generation 0, the same as growth=none).
# Each job uses one core (evaluator.workers: 1) so that parallel jobs never oversubscribe the
# machine.
defaults:
  - override /growth: linear
  - override /learner: multineat
  - override /evaluator: auto   # MuJoCo: batched (mujoco.rollout) on workers threads

morph:
  layout: scene
sim:
  servo: vrep
  # The scenes' moments as they are, on every engine as in ODE: MuJoCo's compiler would
  # balance them (its auto); the other engines take them as given anyway (docs/backends.md,
  # "Likeness to V-REP"). Results committed before: sim.inertia=auto on their command lines.
  inertia: given
episode:
  fitness: head_x
  # The authors' episode starts with one 50 ms simulation step at the scene's zero targets
  # (V-REP's streaming request of the head's position triggers it) before the network's first
  # output: 10 physics steps of 5 ms. Every result committed before the preset had it was run
  # with 0; their commands say episode.preroll_steps=0 (docs/study.md).
  preroll_steps: 10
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
