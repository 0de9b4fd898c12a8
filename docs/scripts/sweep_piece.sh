# Sourced by fidelity_runs.sh and study_runs.sh: run_piece NAME OVERRIDES... runs one sweep
# of "$py" -m morphdev "${common[@]}" OVERRIDES into "$out/NAME", its output in "$out/NAME.log".
run_piece() {
  local name=$1; shift
  echo "=== $name start $(date -u +%FT%TZ)"
  "$py" -m morphdev "${common[@]}" "$@" hydra.sweep.dir="$out/$name" > "$out/$name.log" 2>&1
  local rc=$?  # before the line below: its $(date) would set $? to date's own status
  echo "=== $name end $(date -u +%FT%TZ) rc=$rc"
}
