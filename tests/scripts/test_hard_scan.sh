#!/usr/bin/env bash
# Random hard HCS cases (tests/ref/hard_scan.json, made by tests/ref/hard_scan.py
# with the mpmath reference): every one must be answered, and its
# meta.error_estimate must not be smaller than its true error.
# Env: GM_BIN = folder holding granmix (default: bin/ of this tree).
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
GM_BIN=${GM_BIN:-$root/bin}
refs=$root/tests/ref/hard_scan.json
py=/usr/bin/python3
[ -x "$py" ] || py=python3

if [ ! -x "$GM_BIN/granmix" ]; then
  echo "test_hard_scan: $GM_BIN/granmix not found"
  echo "0 passed, 1 failed"
  exit 1
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$py" "$root/tests/ref/compare.py" split "$refs" "$tmp" || { echo "0 passed, 1 failed"; exit 1; }

runner=()
command -v timeout >/dev/null 2>&1 && runner=(timeout 60)
while read -r id endpoint; do
  "${runner[@]}" "$GM_BIN/granmix" "$endpoint" "$tmp/$id.request.json" \
    >"$tmp/$id.out.json" 2>"$tmp/$id.err"
  echo $? >"$tmp/$id.rc"
done <"$tmp/list"

"$py" "$root/tests/ref/compare.py" scan "$refs" "$tmp"
