#!/usr/bin/env bash
# Rewrites tests/output/<name>.out from a fresh run of each harness script whose name matches $1
# (a grep pattern; all by default). Run after an intended change of output, then review `git diff`.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
export srcdir=$top/tests OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
for s in "$top"/build/harness/tests/run*.sh; do
  name=$(basename "$s" .sh); name=${name#run}
  printf '%s\n' "$name" | grep -q -- "${1:-.}" || continue
  bash "$s" > /dev/null 2>&1 || true
  cp "$top/build/harness/tests/run$name/$name.tmp" "$top/tests/output/$name.out"
  echo "refreshed tests/output/$name.out"
done
