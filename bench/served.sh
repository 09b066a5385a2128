#!/usr/bin/env bash
# The request path's floors, measured in one run, and the served path beside
# a served peer (FastAPI + uvicorn + scipy):
#
#   bash bench/served.sh BENCH_BINARY BIN_DIR OUT_DIR > table.md
#
# OUT_DIR must hold closed_1000.json, closed_10000.json and given_100.json
# (bench/report.py requests).  In process (bench floors): parsing the 1000
# times, the physics, rendering, the whole gm_api_handle.  Served (wrk,
# medians of its latency distribution): GET /healthz (the HTTP floor), the
# Fig. 1 request with 1000 explicit times, the 1e4-point response and the
# given start, on 1 and on 16 connections, for granmixd and for the peer.
# Noise: wrk's p50 and p99 over SECONDS (default 5) per row; the peer runs
# on one uvicorn worker, granmixd on its default threads.
set -euo pipefail
cd "$(dirname "$0")/.."
BENCH=$1
BIN=$2
OUT=$3
SECONDS_PER=${GM_SERVED_SECONDS:-5}
PY=/usr/bin/python3
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null' EXIT

# floors in process
printf '| in process (median) | request bytes | response bytes | time |\n|---|---:|---:|---:|\n'
for f in closed_1000 closed_10000 given_100; do
    "$BENCH" floors msd "$OUT/$f.json" > "$OUT/floors_$f.tsv"
    awk -F'\t' -v f="$f" 'NR > 1 { printf "| %s: %s | %s | %s | %.1f µs |\n", f, $1, \
        ($1 == "parse" ? $6 : ""), ($1 == "render" || $1 == "whole" ? $6 : ""), $2 * 1e6 }' \
        "$OUT/floors_$f.tsv"
done
echo

# wrk's Lua: POST the file's bytes
post_lua() {
    printf 'wrk.method = "POST"\nwrk.headers["Content-Type"] = "application/json"\n'
    printf 'local f = io.open("%s", "rb")\nwrk.body = f:read("*a")\nf:close()\n' "$1"
    # p50 and p99 in µs and requests/s, on one line for the table
    printf 'done = function(summary, latency, requests)\n'
    printf '  io.write(string.format("WRK %%d %%.1f %%.1f %%.1f %%d\\n", summary.requests,\n'
    printf '    summary.requests / (summary.duration / 1e6), latency:percentile(50),\n'
    printf '    latency:percentile(99), summary.errors.status + summary.errors.connect +\n'
    printf '    summary.errors.read + summary.errors.write + summary.errors.timeout))\nend\n'
}
get_lua() {
    printf 'done = function(summary, latency, requests)\n'
    printf '  io.write(string.format("WRK %%d %%.1f %%.1f %%.1f %%d\\n", summary.requests,\n'
    printf '    summary.requests / (summary.duration / 1e6), latency:percentile(50),\n'
    printf '    latency:percentile(99), summary.errors.status + summary.errors.connect +\n'
    printf '    summary.errors.read + summary.errors.write + summary.errors.timeout))\nend\n'
}
get_lua > "$OUT/get.lua"
for f in closed_1000 closed_10000 given_100; do post_lua "$OUT/$f.json" > "$OUT/post_$f.lua"; done

wait_port() { # PORT: until it answers /healthz
    for _ in $(seq 200); do
        curl -sf "http://127.0.0.1:$1/healthz" >/dev/null 2>&1 && return 0
        sleep 0.05
    done
    echo "served.sh: nothing answers on port $1" >&2
    return 1
}

row() { # SERVER PORT WHAT PATH LUA CONNECTIONS
    local line
    line=$(wrk -t $(($6 < 2 ? 1 : 2)) -c "$6" -d "${SECONDS_PER}s" -s "$5" "http://127.0.0.1:$2$4" |
        grep '^WRK ' || true)
    [ -n "$line" ] || { echo "served.sh: wrk gave no summary for $1 $3" >&2; exit 1; }
    read -r _ n rps p50 p99 errs <<<"$line"
    printf '| %s | %s | %d | %.0f | %.0f | %.0f | %d |\n' "$1" "$3" "$6" "$rps" "$p50" "$p99" "$errs"
}

"$BIN/granmixd" --port 0 2>"$OUT/granmixd_served.log" &
pids+=($!)
port=
for _ in $(seq 200); do
    port=$(sed -n 's/^granmixd listening on 127\.0\.0\.1:\([0-9][0-9]*\)$/\1/p' "$OUT/granmixd_served.log")
    [ -n "$port" ] && break
    sleep 0.05
done
wait_port "$port"
PEER_PORT=$((port + 1))
$PY bench/peer/fastapi_peer.py "$PEER_PORT" 2>"$OUT/peer_served.log" &
pids+=($!)
wait_port "$PEER_PORT"

printf '| server | request | connections | requests/s | p50 µs | p99 µs | errors |\n'
printf '|---|---|---:|---:|---:|---:|---:|\n'
for c in 1 16; do
    row granmixd "$port" "GET /healthz" /healthz "$OUT/get.lua" $c
    row granmixd "$port" "Fig. 1, 1000 times (closed form)" /v1/msd "$OUT/post_closed_1000.lua" $c
    row granmixd "$port" "1e4 points (closed form)" /v1/msd "$OUT/post_closed_10000.lua" $c
    row granmixd "$port" "given start, 100 times" /v1/msd "$OUT/post_given_100.lua" $c
done
for c in 1 16; do
    row "FastAPI peer" "$PEER_PORT" "GET /healthz" /healthz "$OUT/get.lua" $c
    row "FastAPI peer" "$PEER_PORT" "Fig. 1, 1000 times (closed form)" /v1/msd "$OUT/post_closed_1000.lua" $c
    row "FastAPI peer" "$PEER_PORT" "given start, 100 times" /v1/msd "$OUT/post_given_100.lua" $c
done
