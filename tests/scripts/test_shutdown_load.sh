#!/usr/bin/env bash
# Graceful shutdown under load, and a short soak.
#  1. granmixd at saturation (wrk: /healthz, the Fig. 1 MSD, a given start,
#     an invalid request) with four computations of about a second in
#     flight; SIGTERM: the computations are answered 200 (Connection: close),
#     new connections are refused, the server exits 0 well within
#     --shutdown-seconds, and wrk stops by itself.
#  2. tests/load/soak.sh for GM_SOAK_SECONDS (default 15): every answer as
#     expected, memory flat, exit 0 on SIGTERM (`make soak` is the long run).
# Loopback only, bounded in time.  Ends with "N passed, M failed".
set -u
# root, GM_BIN, PY, tmp, check, the counters, the server's start and the
# cleanup of every process started (the servers and the wrk helpers).
. "$(dirname "$0")/../http/harness.sh"
if ! command -v wrk >/dev/null; then
    echo "not ok - wrk is not installed (make deps-rel)"
    echo "0 passed, 1 failed"
    exit 1
fi

start server --shutdown-seconds 20 --access-log off ||
    { echo "not ok - the server did not start"; echo "0 passed, 1 failed"; exit 1; }
port=$PORT
srv=$PID
U=http://127.0.0.1:$port
curl -s -m 5 "$U/v1/example" >"$tmp/example.json"
printf '{"species":[{"mass":-1,"diameter":1,"density":0.001}],"restitution":{"normal":0.5,"tangential":0.5},"times":[1]}' >"$tmp/bad.json"
"$PY" -c "
import json
sp = [{'mass': 1 + i, 'diameter': 1 + 0.01 * i, 'density': 1e-4, 'T_tr': 1 + 0.1 * i, 'T_rot': 2} for i in range(32)]
print(json.dumps({'species': sp, 'restitution': {'normal': 0.5, 'tangential': 0.5}, 'start': 'given',
                  'tolerance': 1e-13, 'times': {'from': 0.01, 'to': 1e4, 'points': 200}}))" >"$tmp/second.json"

for k in "healthz GET /healthz - 200" "msd POST /v1/msd example.json 200" \
         "given POST /v1/msd $root/tests/cases/given_start.json 200" "bad POST /v1/msd bad.json 422"; do
    set -- $k
    body=
    case $4 in -) ;; /*) body=$4 ;; *) body=$tmp/$4 ;; esac
    GM_WRK_METHOD=$2 GM_WRK_BODY=$body GM_WRK_EXPECT=$5 GM_WRK_OUT=$tmp/$1.json \
        timeout 30 wrk -t1 -c8 -d6s --timeout 5s -s "$root/tests/load/mixed.lua" "$U$3" >"$tmp/$1.wrk" 2>&1 &
    helpers+=($!)
done
sleep 2
"$PY" "$root/tests/http/inflight.py" "$port" "$srv" "$tmp/second.json" 4 >"$tmp/inflight.json"
t0=$(date +%s%N)
wait "$srv"
rc=$?
ms=$(( ($(date +%s%N) - t0) / 1000000 ))
srv=
wait "${helpers[@]}" 2>/dev/null
wrk_rc=$?
helpers=()
check "SIGTERM under load: the 4 computations in flight are answered 200, with Connection: close" \
    "$PY" -c "
import json, sys
d = json.load(open(sys.argv[1]))
print('#  ', d)
sys.exit(not (d['statuses'] == [200] * 4 and all(d['connection_close'])))" "$tmp/inflight.json"
check "SIGTERM under load: new connections are refused" \
    "$PY" -c "import json, sys; sys.exit(not json.load(open(sys.argv[1]))['refused'])" "$tmp/inflight.json"
check "SIGTERM under load: exit 0 in $ms ms after the last answer, well within --shutdown-seconds" \
    test "$rc" = 0 -a "$ms" -lt 15000
check "the server logged its stop" grep -q 'granmixd: stopped' "$tmp/server.log"
served=1
for k in healthz msd given bad; do
    "$PY" -c "
import json, sys
d = json.load(open(sys.argv[1]))
print('#   %s: %d requests, %d unexpected statuses, socket errors %s' % (sys.argv[2], d['requests'], d['unexpected'], d['errors']))
sys.exit(not (d['requests'] > 0 and d['unexpected'] == 0))" "$tmp/$k.json" "$k" || served=0
done
check "wrk stopped by itself; before the stop every answer had its expected status" test $served = 1
check "no sanitizer report or library panic in the server log" \
    bash -c "! grep -E 'Sanitizer|runtime error:|MHD_PANIC|Fatal error' '$tmp/server.log'"

secs=${GM_SOAK_SECONDS:-15}
bash "$root/tests/load/soak.sh" "$GM_BIN" "$secs" --no-results >"$tmp/soak.out" 2>&1
rc=$?
grep -E '^\| |^Server RSS|^Verdict' "$tmp/soak.out" | sed 's/^/#   /'
check "a ${secs} s soak: every answer as expected, memory flat, exit 0 on SIGTERM" test "$rc" = 0

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
