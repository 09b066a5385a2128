#!/usr/bin/env bash
# granmixd under valgrind memcheck: start it, send every endpoint, a
# streamed sweep, errors, 200 mutated requests and the header and body
# limit probes, then SIGTERM; memcheck must report no error and no leak
# (the exit status is 99 if it does), and the server must exit 0.
# Usage: valgrind_server.sh BINDIR      (make valgrind runs it)
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
bindir=${1:?usage: valgrind_server.sh BINDIR}
if [ -x /usr/bin/python3 ]; then PY=/usr/bin/python3; else PY=python3; fi
tmp=$(mktemp -d)
srv=
cleanup() {
    [ -n "$srv" ] && kill -9 "$srv" 2>/dev/null
    wait 2>/dev/null
    rm -rf "$tmp"
}
trap cleanup EXIT
valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect,possible \
    --show-leak-kinds=definite,indirect,possible "$bindir/granmixd" --port 0 --compute-seconds 5 \
    --access-log off 2>"$tmp/server.log" &
srv=$!
port=
for _ in $(seq 300); do
    port=$(sed -n 's/^granmixd listening on 127\.0\.0\.1:\([0-9][0-9]*\)$/\1/p' "$tmp/server.log")
    [ -n "$port" ] && break
    sleep 0.1
done
[ -n "$port" ] || { echo "valgrind: granmixd did not start"; cat "$tmp/server.log"; exit 1; }
U=http://127.0.0.1:$port
codes=
c() { codes="$codes $(curl -s -m 60 -o /dev/null -w '%{http_code}' "$@")"; }
c "$U/healthz"
c "$U/v1/version"
c "$U/openapi.json"
c "$U/metrics"
c "$U/"
curl -s -m 10 "$U/v1/example" >"$tmp/example.json"
for ep in temperatures diffusion msd; do
    c -H 'Content-Type: application/json' --data-binary @"$tmp/example.json" "$U/v1/$ep"
    c -H 'Accept: text/csv' -H 'Content-Type: application/json' --data-binary @"$root/tests/cases/given_start.json" "$U/v1/$ep"
done
"$PY" -c "
import json, sys
d = json.load(open(sys.argv[1]))
print(json.dumps(d['fig4_holdback']['sweep']))" "$root/tests/sweep/cases.json" >"$tmp/sweep.json"
c -H 'Content-Type: application/json' --data-binary @"$tmp/sweep.json" "$U/v1/sweep"
c -H 'Accept: application/x-ndjson' -H 'Content-Type: application/json' --data-binary @"$tmp/sweep.json" "$U/v1/sweep"
printf '{"species":[{"mass":1,"diameter":1,"density":0.01}],"restitution":{"normal":0.8,"tangential":0.4},"times":[0,1],"simulation":{"particles":200,"replicas":2}}' >"$tmp/sim.json"
c -H 'Content-Type: application/json' --data-binary @"$tmp/sim.json" "$U/v1/simulate"
c -H 'Content-Type: application/json' --data-binary '{"species": [' "$U/v1/msd"
c -X DELETE "$U/v1/msd"
"$PY" "$root/tests/http/mutate.py" "$port" 200 11 >"$tmp/mutate.json" || { echo "valgrind: mutated requests failed"; cat "$tmp/mutate.json"; }
"$PY" "$root/tests/http/hostile.py" limits "$port" >"$tmp/limits.json"
kill -TERM "$srv"
wait "$srv"
rc=$?
srv=
echo "valgrind: granmixd answered$codes, 200 mutated requests and the limit probes; exit $rc"
if [ "$rc" != 0 ] || grep -qE '^==[0-9]+==' "$tmp/server.log"; then
    grep -E '^==[0-9]+==' "$tmp/server.log" | head -60
    echo "valgrind: granmixd is not clean"
    exit 1
fi
echo "valgrind: granmixd clean"
