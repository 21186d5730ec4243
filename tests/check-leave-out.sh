#!/usr/bin/env bash
# A scene that does not use tides, the geographic grid or probes must not create them: -log_view of
# the ridging scene lists one TS (the momentum solve) and no tide event, the Liaodong Bay scene two
# TS (momentum and tide); -malloc_view gives the memory of each. Coriolis and tilt are switched off
# in the forcing and never evaluated when a scene leaves them out (src/forcing.h).
set -u
exe=$1
top=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$top" || exit 1
fail=0
run() { # name, then options
  local name=$1; shift
  "$exe" "$@" -ts_max_time 3600 -icepic_quiet -output_fields 0 -output_prefix "$work/$name" -log_view -malloc_view > "$work/$name.log" 2>&1 ||
    { echo "FAIL: the $name run failed"; cat "$work/$name.log" | tail -20; exit 1; }
}
count() { # sum of the creations of an object class in the -log_view tables
  awk -v cls="$2" '$1 == cls && $2 ~ /^[0-9]+$/ { n += $2 } END { print n + 0 }' "$work/$1.log"
}
run ridging -options_file options/ridging.opts -ts_dt 300
run liaodong -options_file options/liaodong.opts -tide_spinup 43200
for name in ridging liaodong; do
  ts=$(count "$name" TS)
  tide=$(grep -c "IceTideRHS" "$work/$name.log")
  mal=$(grep -m1 "Maximum memory PetscMalloc()ed" "$work/$name.log" | sed 's/.*PetscMalloc()ed \([0-9]*\) maximum size of entire process \([0-9]*\).*/\1 bytes (process \2 bytes)/')
  echo "info: $name: $ts TS object(s) created, tide events in -log_view: $tide, PetscMalloc maximum $mal"
  want_ts=1; [ "$name" = liaodong ] && want_ts=2
  if [ "$ts" != "$want_ts" ]; then echo "FAIL: $name created $ts TS objects, not $want_ts"; fail=1; fi
  if [ "$name" = ridging ] && [ "$tide" != 0 ]; then echo "FAIL: the ridging scene ran the tide model"; fail=1; fi
  if [ "$name" = ridging ] && [ -e "$work/ridging_probes.csv" ]; then echo "FAIL: the ridging scene wrote probes"; fail=1; fi
done
[ $fail -eq 0 ] && echo "pass: the ridging scene creates no tide model, no probes and no second TS" || exit 1
