#!/usr/bin/env bash
# The second study (docs/development.md, "The second study"): the three development
# conditions of +experiment=development_study on MuJoCo, 10 seeds each, 2 one-core jobs at a
# time. Run it from a checkout of the commit the committed results name, with that
# checkout's Python (so that code changed meanwhile never leaks into half a study):
#
#   git worktree add ../study-tree <commit> && cd ../study-tree
#   python -m venv .venv && .venv/bin/pip install -e '.[all]'
#   bash docs/scripts/development_study.sh .venv/bin/python ../study-sweeps
#
# It writes <sweeps dir>/development_study/ and then <sweeps dir>/paper_quadruped/, the paper's
# two conditions (its reference G = 0 and schedule G = 60: the command of fidelity run (a),
# docs/results/paper_quadruped, run again here so that every condition's best controllers can
# be replayed for robustness); the same line again resumes them (finished jobs are left
# alone). Then, from the main checkout:
#
#   python -m morphdev.robustness <sweeps dir>/development_study <sweeps dir>/paper_quadruped \
#       --out <sweeps dir>/robustness.csv
#   python -m morphdev.analyze <sweeps dir>/development_study <sweeps dir>/paper_quadruped \
#       --analyzer conditions --set robustness=<sweeps dir>/robustness.csv --out docs/results/development_study
set -u
py=${1:?python of the checkout}; out=${2:?folder for the sweeps}
. "$(dirname "$0")/sweep_piece.sh"
mkdir -p "$out"
common=(-m +experiment=development_study hydra/launcher=joblib hydra.launcher.n_jobs=2 progress=false)
run_piece development_study
# episode.preroll_steps=0 sim.inertia=auto: the committed results ran before +experiment=paper
# started each episode with the authors' 50 ms preroll and had MuJoCo step the scenes' moments
# as given; these two keep this script reproducing them.
common=(-m +experiment=paper episode.preroll_steps=0 sim.inertia=auto morph=quadruped growth.until=0,60 'seed=range(10)'
        hydra/launcher=joblib hydra.launcher.n_jobs=2 progress=false)
run_piece paper_quadruped
