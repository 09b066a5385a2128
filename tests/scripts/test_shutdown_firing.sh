#!/usr/bin/env bash
# Shutdown with kept-alive clients firing through SIGTERM (tests/http/
# firing.py: /healthz, MSD, NDJSON sweep streams, simulations with their
# threads), three rounds.  The order that makes it safe: stop accepting,
# drain the requests in flight, drain the compute pool (a request that
# comes on a kept-alive connection now is refused 503), stop the daemon,
# free the pool.  Checks: only 200 and 503 answers, the server exits 0, and
# its stderr holds no sanitizer report - the point of running this suite
# with the ASan build (make san-test) and the ThreadSanitizer one (make
# tsan-test).  About 15 s (longer under the sanitizers).  Ends with
# "N passed, M failed".  tests/http/slow_stop.c, preloaded, holds the
# daemon's stop back 300 ms: requests from idle kept-alive connections land
# between the pool's drain and the daemon's stop.
set -u

. "$(dirname "$0")/../http/harness.sh"

if [ ! -x "$GM_BIN/granmixd" ]; then
    echo "not ok - $GM_BIN/granmixd is missing: build first (make)"
    echo "0 passed, 1 failed"
    exit 1
fi
export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=0 second_deadlock_stack=1}"
# The sanitizers' runtimes want to come first; the shim does not mind.
export ASAN_OPTIONS="${ASAN_OPTIONS:-verify_asan_link_order=0}"
cc -shared -fPIC -O1 -o "$tmp/slow_stop.so" "$HTTP/slow_stop.c" -ldl || {
    echo "not ok - cannot build tests/http/slow_stop.c"
    echo "0 passed, 1 failed"
    exit 1
}

for round in 1 2 3; do
    LD_PRELOAD=$tmp/slow_stop.so start "r$round" --shutdown-seconds 10 --access-log off --workers 2 || {
        not_ok "round $round: server starts"
        continue
    }
    "$PY" "$HTTP/firing.py" "$PORT" "$PID" "$((round + 1))" >"$tmp/r$round.json" 2>"$tmp/r$round.err"
    wait "$PID"
    rc=$?
    sed 's/^/# /' "$tmp/r$round.json"
    check "round $round: only 200 and 503 answers, no timeout, requests served before SIGTERM" \
        "$PY" -c "import json,sys; d=json.load(open('$tmp/r$round.json'));
sys.exit(0 if not d['errors'] and set(d['statuses']) <= {'200','503'} and d['before_sigterm'] > 0
         else 1)"
    check "round $round: the server exits 0" test "$rc" = 0
    if grep -qE 'Sanitizer|runtime error:|data race|heap-use-after-free|LeakSanitizer' "$tmp/r$round.log"; then
        not_ok "round $round: no sanitizer report"
        grep -E -A30 'Sanitizer|runtime error:' "$tmp/r$round.log" | head -60 | sed 's/^/#   /'
    else
        ok "round $round: no sanitizer report"
    fi
done

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
