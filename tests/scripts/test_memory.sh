#!/usr/bin/env bash
# --max-memory as a bound on what requests hold (api/budget.h): granmixd
# with --max-memory 64M and 8 compute threads under six concurrent sweeps of about 20 MB of JSON,
# four NDJSON streams of the same read by a slow client, and eight 3 MB
# bodies (tests/http/memory_load.py).  The resident memory, sampled every
# 10 ms, stays within the limit plus the idle process's; the requests that
# do not fit get 503 problem documents; every other answer is 200, and
# each kind is served at least once (a sweep takes its whole collector up
# front, so those that fit run and the others are refused at once).
# Twice; then the account is empty again: one such sweep alone is served.
# About 25 s.  Ends with "N passed, M failed".
set -u

. "$(dirname "$0")/../http/harness.sh"

if [ ! -x "$GM_BIN/granmixd" ]; then
    echo "not ok - $GM_BIN/granmixd is missing: build first (make)"
    echo "0 passed, 1 failed"
    exit 1
fi
LIMIT=$((64 << 20))
# A sanitizer's runtime holds shadow memory and a quarantine of freed blocks
# (hundreds of MiB): the resident size says nothing about the account then.
# Those builds check the answers only; the plain build (make test runs both)
# checks the resident size.
sanitized=0
nm "$GM_BIN/granmixd" 2>/dev/null | grep -qE '__(asan|tsan)_init' && sanitized=1
start mem --max-memory 64M --workers 8 --access-log off || { echo "0 passed, 1 failed"; exit 1; }
for round in 1 2; do
    "$PY" "$HTTP/memory_load.py" "$PORT" "$PID" "$LIMIT" >"$tmp/m$round.json"
    sed 's/^/# /' "$tmp/m$round.json"
    if [ "$sanitized" = 1 ]; then
        echo "# round $round: sanitizer build, resident size not compared"
    else
    check "round $round: sampled RSS within --max-memory plus the idle RSS" \
        "$PY" -c "import json,sys; d=json.load(open('$tmp/m$round.json'));
print('#   peak %.1f MiB, idle %.1f MiB, limit %.0f MiB' % (d['peak_rss']/2**20, d['idle_rss']/2**20, d['limit']/2**20));
idle = json.load(open('$tmp/m1.json'))['idle_rss']; sys.exit(0 if d['peak_rss'] <= idle + d['limit'] else 1)"
    fi
    check "round $round: requests past the limit get 503 problems, the others 200" \
        "$PY" -c "import json,sys; r=json.load(open('$tmp/m$round.json'))['results'];
ok = all(k.split()[1] == '200' or (k.split()[1] == '503' and len(k.split()) == 3 and
         k.split()[2] in ('/problems/overloaded', '/problems/out-of-memory')) for k in r)
refused = sum(n for k, n in r.items() if k.split()[1] == '503')
served = {k.split()[0] for k in r if k.split()[1] == '200'}
sys.exit(0 if ok and refused > 0 and served == {'sweep', 'stream', 'body'} else 1)"
done
# The account is back to empty: one such sweep alone is served.
"$PY" -c "import sys; sys.path.insert(0, '$HTTP'); import memory_load; sys.stdout.buffer.write(memory_load.SWEEP)" >"$tmp/sweep.json"
code=$(req alone -H 'Content-Type: application/json' --data-binary @"$tmp/sweep.json" "http://127.0.0.1:$PORT/v1/sweep")
check "afterwards the account is empty: one large sweep alone is served (200)" test "$code" = 200
stop "$PID"
check "SIGTERM: exit 0" test $? = 0

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
