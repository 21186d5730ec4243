#!/usr/bin/env bash
# Proves that a wrong reference output fails the harness: copy a generated script, point it at a
# corrupted copy of its reference, and expect harness-check.sh to fail on it.
set -u
script=$1
check=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
ref=$(grep -o "[^ ]*/tests/output/[^ ]*\.out" "$script" | head -n 1)
[ -f "$ref" ] || { echo "selftest: reference output not found in $script"; exit 1; }
sed 's/pass:/PASS-CORRUPTED:/' "$ref" > "$tmp/broken.out"
cmp -s "$ref" "$tmp/broken.out" && { echo "selftest: could not corrupt $ref"; exit 1; }
sed "s#$ref#$tmp/broken.out#" "$script" > "$(dirname "$script")/selftest-broken.sh"
if "$check" "$(dirname "$script")/selftest-broken.sh" > "$tmp/log" 2>&1; then
  cat "$tmp/log"; echo "selftest: a corrupted reference output was NOT detected"; rm -f "$(dirname "$script")/selftest-broken.sh"; exit 1
fi
rm -f "$(dirname "$script")/selftest-broken.sh"
grep -q '^ *not ok' "$tmp/log" || { cat "$tmp/log"; echo "selftest: failed, but not through the diff"; exit 1; }
echo "selftest: the corrupted reference output was detected (not ok), as it must be"
