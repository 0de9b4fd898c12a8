# hydra/launcher=slurm: submitit_slurm with morphdev's defaults (one SLURM array task per
# job of the sweep). Every key of hydra-submitit-launcher's submitit_slurm can be set on
# the command line, e.g. hydra.launcher.partition=short hydra.launcher.account=myproj.
#
# Cores: one job gets cpus_per_task cores, and the evaluator's workers: 0 means "the cores
# SLURM gave this task" (CPU affinity). The presets (+experiment=paper, paper_small) set
# evaluator.workers=1 to match cpus_per_task: 1 (630 one-core tasks pack best); for fewer,
# faster tasks raise both: hydra.launcher.cpus_per_task=4 evaluator.workers=0.
# Time: a paper run (50 x 300 episodes) takes minutes on one core (docs/study.md has the
# numbers); timeout_min: 60 leaves a wide margin on a slower node. Near the limit SLURM
# signals (signal_delay_s before it); submitit requeues the job (up to max_num_timeout
# times) and the run resumes from its checkpoint.json, losing at most one generation.
# docs/cluster.md: the whole study on a cluster; tests/cluster/test_slurm.py runs this
# launcher on a real SLURM queue.
defaults:
  - submitit_slurm
  - _self_

name: morphdev   # the job name squeue shows (Hydra's job name here would be __main__)
timeout_min: 60
cpus_per_task: 1
mem_gb: 2
signal_delay_s: 120
max_num_timeout: 3
