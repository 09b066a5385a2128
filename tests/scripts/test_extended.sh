#!/usr/bin/env bash
# The extended model ("model": "extended") through the command line against
# independent re-implementations: of its memory (tests/extended/check.py),
# of its non-Maxwellian HCS (tests/extended/check_hcs.py), and from a given
# start against an independent integration (tests/extended/given_check.py).
# Ends with "N passed, M failed" over all three.
set -u
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3
[ -x "$py" ] || py=python3
bin="${GM_BIN:-$here/../../bin}"
total_p=0 total_f=0 st=0
for check in check.py check_hcs.py given_check.py; do
    rc=0
    out=$("$py" "$here/../extended/$check" "$bin") || rc=1
    [ "$rc" -eq 0 ] || st=1
    printf '%s\n' "$out" | sed '$d'
    last=$(printf '%s\n' "$out" | tail -n 1)
    p=$(printf '%s' "$last" | sed -n 's/^\([0-9]*\) passed, \([0-9]*\) failed$/\1/p')
    f=$(printf '%s' "$last" | sed -n 's/^\([0-9]*\) passed, \([0-9]*\) failed$/\2/p')
    if [ -z "$p" ]; then
        echo "FAIL $check did not finish: $last"
        p=0 f=1
    elif [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then
        echo "FAIL $check exited non-zero after counting no failure"
        f=1
    fi
    total_p=$((total_p + p))
    total_f=$((total_f + f))
done
echo "$total_p passed, $total_f failed"
[ "$st" -eq 0 ] && [ "$total_f" -eq 0 ]
