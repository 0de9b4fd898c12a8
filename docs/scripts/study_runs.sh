#!/usr/bin/env bash
# The study at scale of docs/study.md: the paper's key settings on all three robots (MuJoCo)
# and the quadruped on pybullet and DART, in pieces, 2 one-core jobs at a time. Run it from a
# checkout of one fixed commit with that checkout's Python (as docs/scripts/fidelity_runs.sh
# says), e.g.
#
#   bash docs/scripts/study_runs.sh .venv/bin/python ../study-sweeps q80 hex oct pyb dart qrest pyb80 dart80
#
# Each piece writes <sweeps dir>/<name>/; run the same line again to resume. The quadruped's
# reference and G = 60 on MuJoCo are the fidelity run (a) (paper_quadruped), so q80 adds G = 80
# beside it. Then one analysis of all of them, grouped by engine:
#
#   python -m morphdev.analyze <sweeps>/paper_quadruped <sweeps>/mujoco_quadruped_g80 \
#       <sweeps>/mujoco_quadruped_rest <sweeps>/mujoco_hexapod <sweeps>/mujoco_octopod \
#       --out docs/results/mujoco_paper
#   python -m morphdev.analyze <sweeps>/paper_quadruped <sweeps>/mujoco_quadruped_g80 \
#       <sweeps>/pybullet_quadruped <sweeps>/pybullet_quadruped_g80 <sweeps>/dart_quadruped \
#       <sweeps>/dart_quadruped_g80 --by sim --out docs/results/cross_engine_paper
set -u
py=${1:?python of the checkout}; out=${2:?folder for the sweeps}; shift 2
common=(-m +experiment=paper generations=300 hydra/launcher=joblib hydra.launcher.n_jobs=2 progress=false)
. "$(dirname "$0")/sweep_piece.sh"
mkdir -p "$out"
[ $# -gt 0 ] || set -- q80 hex oct pyb dart qrest pyb80 dart80
for which in "$@"; do
  case $which in
    q80) run_piece mujoco_quadruped_g80 morph=quadruped growth.until=80 'seed=range(10)' ;;
    hex) run_piece mujoco_hexapod morph=hexapod growth.until=0,20,100 'seed=range(10)' ;;
    oct) run_piece mujoco_octopod morph=octopod growth.until=0,100 'seed=range(10)' ;;
    pyb) run_piece pybullet_quadruped sim=pybullet morph=quadruped growth.until=0,60 'seed=range(5)' ;;
    dart) run_piece dart_quadruped sim=dart morph=quadruped growth.until=0,60 'seed=range(5)' ;;
    # the quadruped's other settings (its claim "other G worse or not significant"), and G = 80
    # on the other engines (the paper's second quadruped effect, per engine)
    qrest) run_piece mujoco_quadruped_rest morph=quadruped growth.until=20,40,100,120 'seed=range(10)' ;;
    pyb80) run_piece pybullet_quadruped_g80 sim=pybullet morph=quadruped growth.until=80 'seed=range(5)' ;;
    dart80) run_piece dart_quadruped_g80 sim=dart morph=quadruped growth.until=80 'seed=range(5)' ;;
    *) echo "unknown piece $which (q80, hex, oct, pyb, dart, qrest, pyb80 or dart80)" >&2; exit 2 ;;
  esac
done
