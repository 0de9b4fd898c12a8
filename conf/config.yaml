# morphdev's primary config: the paper's default run (quadruped, linear growth until
# generation 60, NEAT with population 50, 300 generations, MuJoCo).
defaults:
  - sim: mujoco
  - morph: quadruped
  - growth: linear
  - development: schedule
  - learner: neat
  - evaluator: auto
  - tracker: none   # tracker=tensorboard or tracker=mlflow: the run in TensorBoard or MLflow (docs/trackers.md)
  - _self_

generations: 300
seed: 0
progress: true
# Every individual of every generation in individuals.parquet (docs/analysis.md).
individuals: true

# A rerun recording in the run directory (record=false turns it off). The best individual
# of every `every`-th generation (and of the last) is re-simulated with poses captured.
record:
  name: rerun
  every: 5   # a default run's file: ~4 MB (quadruped), ~9 MB (octopod)
  file: recording.rrd

# The episode, shared by every backend (docs/paper.md).
episode:
  control_steps: 30
  control_dt: 0.1
  physics_dt: 0.005
  input_amplitude: 2.0
  input_frequency: 1.0
  input_time: step   # step: sin(k) at control step k (authors' code); seconds: sin(t)
  bias: 1.0
  fitness: head_x    # head_x: the head's final x (authors' code, 0.16 m start included); forward: +x displacement; distance: horizontal distance
  unstable_fitness: -10.0
  max_travel: 50.0
  preroll_steps: 0   # the authors' episode: 10 (50 ms at zero targets before the first control step)
  fall: none         # none: a fall changes nothing (the paper); end: scored where it fell; zero: a fall scores 0
  fall_when: tilt_or_touch  # tilt: the root past fall_angle; touch: its box within fall_height of the ground
  fall_angle: 60.0   # degrees from vertical
  fall_height: 0.005 # m

hydra:
  job:
    chdir: false
  run:
    dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S}
  sweep:
    dir: multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}
  help:
    app_name: morphdev
    header: |
      morphdev: grow a robot's body while it learns to walk.
      One run of the paper's experiment by default; -m sweeps (Hydra multirun).
    footer: |
      Examples:
        python -m morphdev sim=pybullet morph=octopod growth.until=100
        python -m morphdev growth=none generations=50 learner.population=20 seed=3
        python -m morphdev -m morph=quadruped,hexapod growth.until=0,20,60 'seed=range(5)'
      Plugins: python -m morphdev.plugins
      Use --cfg job to print the composed config, --info for Hydra's search path.
