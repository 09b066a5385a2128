#!/usr/bin/env bash
# The README's examples, run as a new user would (tests/docs/readme_check.py):
# every "$ command" in its code blocks runs from the repository's root and
# must print what the README shows under it; the worked example's numbers in
# the text must be those of the output.  A granmixd on a free loopback port
# answers the curl examples (localhost:8080 in the README).  The Fig. 1
# temperatures docs/figures.md states are checked the same way
# (tests/docs/figures_check.py).  Ends with
# "N passed, M failed".
set -u
# root, GM_BIN, PY, tmp and the server's start and cleanup.
. "$(dirname "$0")/../http/harness.sh"
if ! start server --access-log off; then
    echo "not ok - granmixd did not start: $(head -c 300 "$tmp/server.log")"
    echo "0 passed, 1 failed"
    exit 1
fi
port=$PORT
"$PY" "$root/tests/docs/readme_check.py" "$root/README.md" "$root" "$GM_BIN" "$port" >"$tmp/readme.out"
rc1=$?
"$PY" "$root/tests/docs/figures_check.py" "$root" "$GM_BIN" >"$tmp/figures.out"
rc2=$?
# one summary line for both
grep -hv " passed, .* failed$" "$tmp/readme.out" "$tmp/figures.out"
cat "$tmp/readme.out" "$tmp/figures.out" | awk '/ passed, .* failed$/ {p += $1; f += $3} END {print p " passed, " f " failed"}'
[ $rc1 = 0 ] && [ $rc2 = 0 ]
