#!/usr/bin/env bash
# The study of docs/study.md (how it ran: docs/study-log.md): the paper's key settings on all three robots (MuJoCo)
# and the quadruped on pybullet and DART, in pieces, 2 one-core jobs at a time. Run it from a
# checkout of one fixed commit with that checkout's Python (as docs/scripts/fidelity_runs.sh
# says), e.g.
#
#   bash docs/scripts/study_runs.sh .venv/bin/python ../study-sweeps q80 hex oct pyb pybr dart qrest pyb80 dart80
#
# Each piece writes <sweeps dir>/<name>/; run the same line again to resume (on the same
# machine: a piece's checkpoints live in the sweeps dir, so on a machine that is not kept a
# piece must finish before the machine stops, or its unfinished seeds be run again later into
# another folder, which the analysis takes as part of the same design). The quadruped's
# reference and G = 60 on MuJoCo are the fidelity run (a) (paper_quadruped), so q80 adds G = 80
# beside it. Each finished piece is analyzed alone, by engine, and its folder committed:
#
#   python -m morphdev.analyze <sweeps>/<name> --by sim --out docs/results/<name>
#
# and the study is read from the committed runs.csv files (the pieces committed before their
# runs.csv recorded the engine were all MuJoCo: --fill says so):
#
#   python -m morphdev.analyze docs/results/mujoco_quadruped/runs.csv \
#       docs/results/mujoco_quadruped_rest/runs.csv docs/results/mujoco_hexapod/runs.csv \
#       docs/results/mujoco_octopod/runs.csv --fill sim=mujoco --out docs/results/mujoco_paper
#   python -m morphdev.analyze docs/results/mujoco_quadruped/runs.csv \
#       docs/results/mujoco_quadruped_rest/runs.csv docs/results/pybullet_quadruped/runs.csv \
#       docs/results/dart_quadruped/runs.csv docs/results/quadruped_g80/runs.csv \
#       --by sim --fill sim=mujoco --out docs/results/cross_engine_paper
# (with pyb80 and dart80 instead of g80a and g80b: their two folders in place of quadruped_g80)
set -u
py=${1:?python of the checkout}; out=${2:?folder for the sweeps}; shift 2
# episode.preroll_steps=0 sim.inertia=auto: the committed results ran before +experiment=paper
# started each episode with the authors' 50 ms preroll and had MuJoCo step the scenes' moments
# as given; these two keep this script reproducing them.
common=(-m +experiment=paper episode.preroll_steps=0 sim.inertia=auto generations=300 hydra/launcher=joblib hydra.launcher.n_jobs=2 progress=false)
. "$(dirname "$0")/sweep_piece.sh"
mkdir -p "$out"
[ $# -gt 0 ] || set -- q80 hex oct pyb pybr dart qrest pyb80 dart80
for which in "$@"; do
  case $which in
    q80) run_piece mujoco_quadruped_g80 morph=quadruped growth.until=80 'seed=range(10)' ;;
    hex) run_piece mujoco_hexapod morph=hexapod growth.until=0,20,100 'seed=range(10)' ;;
    oct) run_piece mujoco_octopod morph=octopod growth.until=0,100 'seed=range(10)' ;;
    # oct in two halves for machines that are not kept (joined as darta and dartb):
    octa) run_piece mujoco_octopod morph=octopod growth.until=0,100 'seed=range(5)' ;;
    octb) run_piece mujoco_octopod_rest morph=octopod growth.until=0,100 'seed=range(5,10)' ;;
    pyb) run_piece pybullet_quadruped sim=pybullet morph=quadruped growth.until=0,60 'seed=range(5)' ;;
    # what pyb left unfinished on a machine that was not kept (its seeds 3-4 of
    # G = 60); analyzed with pyb's committed runs.csv, copied back into the sweeps dir so that
    # the run names stay relative to it:
    #   mkdir -p <sweeps>/pybullet_quadruped && cp docs/results/pybullet_quadruped/runs.csv <sweeps>/pybullet_quadruped/
    #   python -m morphdev.analyze <sweeps>/pybullet_quadruped/runs.csv <sweeps>/pybullet_quadruped_rest \
    #       --by sim --out docs/results/pybullet_quadruped
    pybr) run_piece pybullet_quadruped_rest sim=pybullet morph=quadruped growth.until=60 'seed=range(3,5)' ;;
    dart) run_piece dart_quadruped sim=dart morph=quadruped growth.until=0,60 'seed=range(5)' ;;
    # dart in two pieces that each finish within about two hours on a machine that is not kept: seeds 0-2 into
    # dart's own folder, seeds 3-4 into a second one, joined as pybr joins pyb:
    #   python -m morphdev.analyze <sweeps>/dart_quadruped/runs.csv <sweeps>/dart_quadruped_rest \
    #       --by sim --out docs/results/dart_quadruped
    darta) run_piece dart_quadruped sim=dart morph=quadruped growth.until=0,60 'seed=range(3)' ;;
    dartb) run_piece dart_quadruped_rest sim=dart morph=quadruped growth.until=0,60 'seed=range(3,5)' ;;
    # the quadruped's other settings (its claim "other G worse or not significant"), and G = 80
    # on the other engines (the paper's second quadruped effect, per engine)
    qrest) run_piece mujoco_quadruped_rest morph=quadruped growth.until=20,40,100,120 'seed=range(10)' ;;
    qresta) run_piece mujoco_quadruped_rest morph=quadruped growth.until=20,40,100,120 'seed=range(5)' ;;
    qrestb) run_piece mujoco_quadruped_rest2 morph=quadruped growth.until=20,40,100,120 'seed=range(5,10)' ;;
    pyb80) run_piece pybullet_quadruped_g80 sim=pybullet morph=quadruped growth.until=80 'seed=range(5)' ;;
    dart80) run_piece dart_quadruped_g80 sim=dart morph=quadruped growth.until=80 'seed=range(5)' ;;
    # pyb80 and dart80 as one design in parts that each finish within about two hours, read as one with --by sim
    # (as pybr joins pyb). g80a: seeds 0-2 of both engines in one sweep (its jobs go seed by
    # seed, so its last DART run is alone on a core at the end). g80b: seeds 3-4, DART's pair
    # first and then pybullet's, each pair on both cores, the shorter runs last:
    #   python -m morphdev.analyze <sweeps>/quadruped_g80 <sweeps>/quadruped_g80_rest_dart \
    #       <sweeps>/quadruped_g80_rest_pybullet --by sim --out docs/results/quadruped_g80
    g80a) run_piece quadruped_g80 sim=pybullet,dart morph=quadruped growth.until=80 'seed=range(3)' ;;
    g80b) run_piece quadruped_g80_rest_dart sim=dart morph=quadruped growth.until=80 'seed=range(3,5)'
          run_piece quadruped_g80_rest_pybullet sim=pybullet morph=quadruped growth.until=80 'seed=range(3,5)' ;;
    # the quadruped's reference and G = 60 on MuJoCo up to the paper's 30 seeds (seeds 0-9 are
    # fidelity run (a), in docs/results/mujoco_quadruped), read with its committed runs.csv,
    # copied into the sweeps dir as pybr's note says (the run names stay relative to it):
    #   mkdir -p <sweeps>/mujoco_quadruped && cp docs/results/mujoco_quadruped/runs.csv <sweeps>/mujoco_quadruped/
    #   python -m morphdev.analyze <sweeps>/mujoco_quadruped/runs.csv <sweeps>/mujoco_quadruped_30 \
    #       [<sweeps>/mujoco_quadruped_30b] --fill sim=mujoco --out docs/results/mujoco_quadruped_30
    # (q30a / q30b: the same in two halves that each finish within about two hours, the second in its own folder)
    q30) run_piece mujoco_quadruped_30 morph=quadruped growth.until=0,60 'seed=range(10,30)' ;;
    q30a) run_piece mujoco_quadruped_30 morph=quadruped growth.until=0,60 'seed=range(10,20)' ;;
    q30b) run_piece mujoco_quadruped_30b morph=quadruped growth.until=0,60 'seed=range(20,30)' ;;
    *) echo "unknown piece $which (q80, hex, oct, octa, octb, pyb, pybr, dart, darta, dartb, qrest, qresta, qrestb, pyb80, dart80, g80a, g80b, q30, q30a or q30b)" >&2; exit 2 ;;
  esac
done
