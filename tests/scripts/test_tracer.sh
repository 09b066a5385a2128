#!/usr/bin/env bash
# The extended model's tracers (solved from their own kinetic equation,
# docs/theory.md 6.11) against simulations they were never shown: three
# held-out mixtures (data/tracer/heldout_sims.json, seeds 13-15, simulated
# after the conditions were written), judged by tools/tracer_judge.py --check:
# temperature ratios within 5 %, MSD within 10 %, no column more than 1 point
# worse than the paper's model, and each simulation converged (its warm-up
# doubled moves its MSD by less than 3 % + 3 standard errors); and
# meta.model's estimate for each tracer brackets its measured deviation
# (est/2 - 2 points <= |deviation| <= 2 est + 2 points), as the map's must.
# Ends with "N passed, M failed".
set -u
here=$(cd "$(dirname "$0")" && pwd)
root="$here/../.."
bin="${GM_BIN:-$root/bin}"
out=$(python3 "$root/tools/tracer_judge.py" "$bin" "$root/data/tracer/heldout_sims.json" --check)
rc=$?
printf '%s\n' "$out"
rows=$(printf '%s\n' "$out" | grep '^| 1[0-9] ' | grep -vc 'meta.model expects')
fails=$(printf '%s\n' "$out" | grep -c '^FAIL')
# and meta.model's estimate, for temperatures and MSD of each tracer
brackets=$(printf '%s\n' "$out" | grep -c 'meta.model expects.* brackets |')
# 3 mixtures x (2 temperature ratios + 3 MSD times): a row that went missing fails too
if [ "$rc" -eq 0 ] && [ "$fails" -eq 0 ] && [ "$rows" -eq 15 ] && [ "$brackets" -eq 6 ]; then
    echo "1 passed, 0 failed"
    exit 0
fi
echo "FAIL held-out tracers: exit $rc, $fails failing rows, $rows of 15 rows, $brackets of 6 bracketed"
echo "0 passed, 1 failed"
exit 1
