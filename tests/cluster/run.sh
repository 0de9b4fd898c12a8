#!/usr/bin/env bash
# `make cluster-test`: start the test SLURM cluster (slurm_up.sh), run tests/cluster against
# it with PYTHON, stop it again whatever happens (slurm_down.sh). The Ray cluster tests start
# and stop their own Ray nodes.
#
#   tests/cluster/run.sh PYTHON [pytest arguments]
set -euo pipefail
PY=${1:?usage: run.sh PYTHON [pytest arguments]}
shift
HERE=$(cd "$(dirname "$0")" && pwd)
DIR=${SLURM_DIR:-/tmp/morphdev-slurm}

trap '"$HERE/slurm_down.sh" "$DIR"' EXIT
trap 'exit 130' INT  # so that the EXIT trap runs on Ctrl-C and on a CI's SIGTERM too
trap 'exit 143' TERM
"$HERE/slurm_up.sh" "$DIR" >/dev/null
SLURM_CONF="$DIR/slurm.conf" MORPHDEV_CLUSTER_TESTS=1 "$PY" -m pytest -q "$HERE" "$@"
