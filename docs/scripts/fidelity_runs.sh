#!/usr/bin/env bash
# The four fidelity runs of docs/study.md ("Which change reversed the result"), one
# after another, 2 one-core jobs at a time; `e` (named only) is run (a) again with the
# preset's settings of today (its preroll, the scenes' moments on MuJoCo). Run it from a
# checkout of the commit the
# committed results name (so that code changed meanwhile never leaks into half a study),
# with that checkout's Python:
#
#   git worktree add ../fidelity-tree <commit> && cd ../fidelity-tree
#   python -m venv .venv && .venv/bin/pip install -e '.[all]'
#   bash docs/scripts/fidelity_runs.sh .venv/bin/python ../fidelity-sweeps a b c d
#
# Each sweep writes <sweeps dir>/<name>/; run the same line again to resume (finished jobs
# are left alone, unfinished ones continue from their checkpoints). Then:
#
#   python -m morphdev.analyze <sweeps dir>/paper_quadruped --out docs/results/paper_quadruped
set -u
py=${1:?python of the checkout}; out=${2:?folder for the sweeps}; shift 2
# episode.preroll_steps=0 sim.inertia=auto: the committed results ran before +experiment=paper
# started each episode with the authors' 50 ms preroll and had MuJoCo step the scenes' moments
# as given; these two keep this script reproducing them.
common=(-m +experiment=paper episode.preroll_steps=0 sim.inertia=auto morph=quadruped growth.until=0,60 'seed=range(10)'
        hydra/launcher=joblib hydra.launcher.n_jobs=2 progress=false)
. "$(dirname "$0")/sweep_piece.sh"
mkdir -p "$out"
[ $# -gt 0 ] || set -- a b c d   # e (below) only when named
for which in "$@"; do
  case $which in
    a) run_piece paper_quadruped ;;                                   # +experiment=paper
    b) run_piece paper_quadruped_neat learner=neat ;;                 # neat-python instead of MultiNEAT
    c) run_piece paper_quadruped_pd sim.servo=pd ;;                   # MuJoCo's PD servo
    d) run_piece paper_quadruped_compact morph.layout=compact ;;      # the earlier robots
    # (a) with the preset's likeness settings since: the authors' preroll and, on MuJoCo, the
    # scenes' moments as given (the engine whose model they changed most); read beside (a) with
    #   python -m morphdev.analyze docs/results/paper_quadruped/runs.csv <sweeps>/paper_quadruped_likeness \
    #       --by episode.preroll_steps --by sim.inertia --fill episode.preroll_steps=0 --fill sim.inertia=auto \
    #       --out docs/results/paper_quadruped_likeness
    e) run_piece paper_quadruped_likeness episode.preroll_steps=10 sim.inertia=given ;;
    *) echo "unknown run $which (a, b, c, d or e)" >&2; exit 2 ;;
  esac
done
