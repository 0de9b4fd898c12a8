#!/usr/bin/env bash
# The quadruped's question on the authors' engine: +experiment=paper on ODE (with the
# authors' 50 ms preroll), growth until G = 60 against the reference, 10 + 10 seeds, 300
# generations, in five pieces of two seeds (4 runs, 2 one-core jobs at a time) so that each
# piece finishes within about two hours on a machine that is not kept. Run it from a checkout of one
# fixed commit with that checkout's Python (as docs/scripts/fidelity_runs.sh says):
#
#   bash docs/scripts/ode_runs.sh .venv/bin/python ../ode-sweeps a b c d e
#
# Each piece writes <sweeps dir>/ode_quadruped_<piece>/; run the same line again to resume
# (finished jobs are left alone, unfinished ones continue from their checkpoints). Each
# finished piece is analyzed alone and its folder committed, and the pieces are read together
# from the committed runs.csv files:
#
#   python -m morphdev.analyze <sweeps>/ode_quadruped_<piece> --by sim --out docs/results/ode_quadruped_<piece>
#   python -m morphdev.analyze docs/results/ode_quadruped_{a,b,c,d,e}/runs.csv --by sim \
#       --out docs/results/ode_quadruped
set -u
py=${1:?python of the checkout}; out=${2:?folder for the sweeps}; shift 2
common=(-m +experiment=paper sim=ode morph=quadruped growth.until=0,60 generations=300
        hydra/launcher=joblib hydra.launcher.n_jobs=2 progress=false)
. "$(dirname "$0")/sweep_piece.sh"
mkdir -p "$out"
[ $# -gt 0 ] || set -- a b c d e
for which in "$@"; do
  case $which in
    a) run_piece ode_quadruped_a 'seed=range(0,2)' ;;
    b) run_piece ode_quadruped_b 'seed=range(2,4)' ;;
    c) run_piece ode_quadruped_c 'seed=range(4,6)' ;;
    d) run_piece ode_quadruped_d 'seed=range(6,8)' ;;
    e) run_piece ode_quadruped_e 'seed=range(8,10)' ;;
    *) echo "unknown piece $which (a, b, c, d or e)" >&2; exit 2 ;;
  esac
done
