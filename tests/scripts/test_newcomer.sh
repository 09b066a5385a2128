#!/usr/bin/env bash
# What a new user meets first: every response body ends with a newline (the
# GET resources, errors, computations, CSV); `granmixd --help` lists every
# path of the OpenAPI document; a port in use, an address not of this
# machine and a privileged port each give a reason and a remedy;
# `make run PORT=N` listens on N; log-spaced times hit their decades exactly
# in JSON and CSV, from the CLI and the server (0.01, 1, 100, 1e4, 1e6 — not
# 0.9999999999999996).  Ends with "N passed, M failed".
set -u
. "$(dirname "$0")/../http/harness.sh"

start main --access-log off || { echo "0 passed, 1 failed"; exit 1; }
U=http://127.0.0.1:$PORT
MAIN_PID=$PID
ends_nl() { [ -s "$1" ] && [ "$(tail -c 1 "$1" | od -An -c | tr -d ' ')" = '\n' ]; }
curl -s "$U/v1/example" >"$tmp/example.json"
i=0
for spec in "GET /healthz" "GET /v1/version" "GET /v1/example" "GET /openapi.json" "GET /metrics" \
    "GET /no/such/path" "DELETE /v1/msd" "POST /v1/msd" "POST /v1/temperatures" "POST /v1/diffusion" \
    "POST /v1/sweep" "POST /v1/msd csv"; do
    set -- $spec
    i=$((i + 1))
    args=(-X "$1")
    case "$spec" in
    "POST /v1/sweep") printf '{"endpoint":"temperatures","base":%s,"axes":[{"path":"/restitution/normal","from":0.4,"to":0.6,"points":3}]}' \
        "$(cat "$tmp/example.json")" >"$tmp/sweep.json"; args+=(--data-binary @"$tmp/sweep.json") ;;
    "POST /v1/msd csv") args+=(-H 'Accept: text/csv' -H 'Content-Type: application/json' --data-binary @"$tmp/example.json") ;;
    POST*) args+=(--data-binary @"$tmp/example.json") ;;
    esac
    code=$(req "b$i" "${args[@]}" "$U$2")
    check "$spec ($code): the body ends with a newline" ends_nl "$tmp/b$i.b"
done
code=$(req bad -H 'Content-Type: application/json' -d '{"species": [' "$U/v1/msd")
check "a 400 problem document ends with a newline" eval '[ "$code" = 400 ] && ends_nl "$tmp/bad.b"'

# --help names every path the OpenAPI document describes.
"$GM_BIN/granmixd" --help >"$tmp/help.txt"
missing=$("$PY" -c '
import json, sys
doc = json.load(open(sys.argv[1]))
help = open(sys.argv[2]).read().split()
print(" ".join(p for p in doc["paths"] if p not in help))' "$root/api/openapi.json" "$tmp/help.txt")
check "granmixd --help lists every path of openapi.json${missing:+ (missing: $missing)}" test -z "$missing"

# Bind errors: a reason and what to do.
"$GM_BIN/granmixd" --port "$PORT" 2>"$tmp/inuse.log"
rc=$?
check "a port in use: exit 1, says it is in use and how to pick another" \
    eval '[ $rc = 1 ] && grep -q "port is in use" "$tmp/inuse.log" && grep -q -- "--port" "$tmp/inuse.log" && grep -q "PORT=" "$tmp/inuse.log"'
"$GM_BIN/granmixd" --bind 192.0.2.1 --port 0 2>"$tmp/noaddr.log"
check "an address not of this machine: says so and names loopback and any-address" \
    eval 'grep -q "not an address of this machine" "$tmp/noaddr.log" && grep -q "0.0.0.0" "$tmp/noaddr.log"'
if [ "$(id -u)" = 0 ] && command -v setpriv >/dev/null; then
    setpriv --reuid=65534 --regid=65534 --clear-groups "$GM_BIN/granmixd" --port 1 2>"$tmp/priv.log"
    check "a privileged port without privileges: says ports below 1024 need them" \
        grep -q "ports below 1024 need privileges" "$tmp/priv.log"
fi

# make run PORT=N (the Makefile's run target, as a user types it).
P2=$("$PY" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
san=
[ "${GM_BIN##*/}" = bin-san ] && san=SAN=1 # the binaries under test, not a rebuild
(cd "$root" && exec make --no-print-directory run PORT="$P2" $san >"$tmp/run.out" 2>&1) &
run_pid=$!
helpers+=("$run_pid")
ok_run=0
for _ in $(seq 200); do
    [ "$(curl -s -m 1 "http://127.0.0.1:$P2/healthz")" = '{"status":"ok"}' ] && { ok_run=1; break; }
    sleep 0.1
done
check "make run PORT=$P2 serves on $P2" test $ok_run = 1
check "  ... and says so" grep -q "http://127.0.0.1:$P2" "$tmp/run.out"
# make's child, the server: stop it by its own pid
for p in /proc/[0-9]*; do
    [ "$(cat "$p/comm" 2>/dev/null)" = granmixd ] && [ "$(awk '{print $4}' "$p/stat")" = "$run_pid" ] &&
        kill -TERM "${p#/proc/}"
done
wait "$run_pid" 2>/dev/null

# Log-spaced times: exact decades.
grid='{"species":[{"mass":1,"diameter":1,"density":0.001}],"restitution":{"normal":0.5,"tangential":0.5},
       "times":{"from":0.01,"to":1e6,"points":5}}'
echo "$grid" >"$tmp/grid.json"
"$GM_BIN/granmix" msd "$tmp/grid.json" >"$tmp/grid.out"
check "CLI JSON: times are [0.01,1,100,10000,1000000]" grep -q '"times":\[0.01,1,100,10000,1000000\]' "$tmp/grid.out"
"$GM_BIN/granmix" --csv msd "$tmp/grid.json" | cut -d, -f1 | tr '\n' ' ' >"$tmp/grid.csv"
check "CLI CSV: the t column is 0.01 1 100 10000 1000000" test "$(cat "$tmp/grid.csv")" = "t 0.01 1 100 10000 1000000 "
curl -s -H 'Content-Type: application/json' -d @"$tmp/grid.json" "$U/v1/msd" >"$tmp/grid.srv"
check "server JSON: the same bytes as the CLI" cmp -s "$tmp/grid.srv" "$tmp/grid.out"
sweep='{"endpoint":"temperatures","base":{"species":[{"mass":1,"diameter":1,"density":0.001},{"mass":2,"diameter":1,"density":0.001}],
        "restitution":{"normal":0.5,"tangential":0.5}},"axes":[{"path":"/species/1/mass","from":1000,"to":0.001,"points":7,"spacing":"log"}]}'
echo "$sweep" >"$tmp/sweep_log.json"
"$GM_BIN/granmix" sweep "$tmp/sweep_log.json" >"$tmp/sweep_log.out"
check "a log sweep axis from 1000 down to 0.001: [1000,100,10,1,0.1,0.01,0.001]" \
    grep -q '"values":\[1000,100,10,1,0.1,0.01,0.001\]' "$tmp/sweep_log.out"

stop "$MAIN_PID"
check "SIGTERM: exit 0" test $? = 0
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
