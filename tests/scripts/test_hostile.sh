#!/usr/bin/env bash
# granmixd against hostile and careless clients, on loopback only, every
# step bounded in time: security defaults (loopback bind, nosniff, CORS
# closed), bearer-token authentication, slow-loris (trickling heads,
# trickling bodies, idle sockets) while a healthy client is timed, the
# per-address and global connection limits, header and body size limits,
# and work past the compute budget (refused before it runs, or stopped,
# and then no CPU is spent on it).  Each check prints "ok - ..." or
# "not ok - ..."; the last line is "N passed, M failed".  Every server
# started here is killed on exit.
set -u

. "$(dirname "$0")/../http/harness.sh"
js() { "$PY" "$HTTP/jcheck.py" "$tmp/$1.b" "$2"; }
jsf() { "$PY" "$HTTP/jcheck.py" "$1" "$2"; }
is_problem() {
    [ "$(hdr "$1" Content-Type)" = "application/problem+json" ] &&
        js "$1" "d['status'] == $2 and d['type'] == '/problems/$3' and isinstance(d['detail'], str) and isinstance(d['errors'], list)"
}
# cpu_ticks PID: user + system clock ticks the process has used.
cpu_ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }

for f in granmixd granmix; do
    if [ ! -x "$GM_BIN/$f" ]; then
        echo "not ok - $GM_BIN/$f is missing: build first (make)"
        echo "0 passed, 1 failed"
        exit 1
    fi
done

# ---- security defaults -------------------------------------------------------------
# Started without --bind: the default must be loopback.
"$GM_BIN/granmixd" --port 0 2>"$tmp/default.log" &
PID=$!
servers+=("$PID")
for _ in $(seq 100); do grep -q 'listening on' "$tmp/default.log" && break; sleep 0.05; done
check "the default bind is 127.0.0.1" grep -q '^granmixd listening on 127\.0\.0\.1:' "$tmp/default.log"
P=$(sed -n 's/^granmixd listening on 127\.0\.0\.1:\([0-9][0-9]*\)$/\1/p' "$tmp/default.log")
U=http://127.0.0.1:$P
curl -s -m 5 "$U/v1/example" >"$tmp/example.json"
c1=$(req d1 -H 'Origin: https://evil.example' "$U/v1/version")
c2=$(req d2 -X OPTIONS -H 'Origin: https://evil.example' -H 'Access-Control-Request-Method: POST' "$U/v1/msd")
c3=$(req d3 -H 'Origin: https://evil.example' -H 'Content-Type: application/json' --data-binary @"$tmp/example.json" "$U/v1/msd")
t_defaults() {
    for n in d1 d2 d3; do
        [ "$(hdr $n X-Content-Type-Options)" = nosniff ] || return 1
        [ -z "$(hdr $n Access-Control-Allow-Origin)" ] || return 1
        [ -z "$(hdr $n Access-Control-Allow-Methods)" ] || return 1
    done
    test "$c1" = 200 -a "$c3" = 200
}
check "nosniff on every answer; CORS closed: no Access-Control-* for a foreign origin" t_defaults
check "without a token, a loopback server says nothing of tokens" \
    bash -c "! grep -q 'token' '$tmp/default.log'"
stop "$PID"

start exposed --bind 0.0.0.0 && stop "$PID"
check "listening beyond loopback without a token logs a warning" \
    grep -q 'warning: listening beyond loopback without a token' "$tmp/exposed.log"

# ---- bearer token --------------------------------------------------------------------
TOKEN=s3cr3t-Token_0123456789abcdef
GRANMIXD_TOKEN=$TOKEN start auth && A=http://127.0.0.1:$PORT
c_h=$(req a_health "$A/healthz")
c_v=$(req a_none "$A/v1/version")
c_w=$(req a_wrong -H "Authorization: Bearer ${TOKEN}x" "$A/v1/version")
c_p=$(req a_prefix -H "Authorization: Bearer ${TOKEN%?}" "$A/v1/version")
c_b=$(req a_basic -H "Authorization: Basic $(printf 'u:%s' "$TOKEN" | base64 -w0)" "$A/v1/version")
c_ok=$(req a_ok -H "Authorization: Bearer $TOKEN" "$A/v1/version")
c_case=$(req a_case -H "Authorization: bearer   $TOKEN" "$A/v1/version")
c_404=$(req a_404 "$A/no/such/path")
c_post=$(req a_post -H 'Content-Type: application/json' --data-binary @"$tmp/example.json" "$A/v1/msd")
c_post_ok=$(req a_post_ok -H "Authorization: Bearer $TOKEN" -H 'Content-Type: application/json' --data-binary @"$tmp/example.json" "$A/v1/msd")
c_opt=$(req a_opt -X OPTIONS "$A/v1/msd")
c_page=$(req a_page "$A/")
c_pagejs=$(req a_pagejs "$A/web/app.js")
c_pagepost=$(req a_pagepost -X POST "$A/")
t_auth_open() { test "$c_h" = 200 -a "$c_opt" = 204 -a "$c_page" = 200 -a "$c_pagejs" = 200 -a "$c_pagepost" = 401; }
check "token: GET /healthz, OPTIONS and the dashboard's files stay open (a POST to / does not)" t_auth_open
t_auth_missing() {
    is_problem a_none 401 unauthorized && test "$(hdr a_none WWW-Authenticate)" = 'Bearer realm="granmixd"' &&
        is_problem a_basic 401 unauthorized && is_problem a_404 401 unauthorized &&
        is_problem a_post 401 unauthorized
}
check "token: without it (or with Basic) 401 problem, WWW-Authenticate: Bearer, on any path" t_auth_missing
t_auth_wrong() {
    for n in a_wrong a_prefix; do
        is_problem $n 401 unauthorized || return 1
        [ "$(hdr $n WWW-Authenticate)" = 'Bearer realm="granmixd", error="invalid_token"' ] || return 1
    done
}
check "token: a wrong token, or a prefix of the right one, is 401 invalid_token" t_auth_wrong
check "token: the right one (scheme in any case) is served" \
    test "$c_ok" = 200 -a "$c_case" = 200 -a "$c_post_ok" = 200
# A refused upload is answered before its body is sent.
out=$(printf 'POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: 3000000\r\n\r\n' |
    "$PY" "$HTTP/raw.py" "$PORT" --wait 2 | head -1 | tr -d '\r')
check "token: a POST without it is refused before its body is read" test "$out" = "HTTP/1.1 401 Unauthorized"
check "token: the log says a token is required, and never shows it" \
    bash -c "grep -q 'bearer token required' '$tmp/auth.log' && ! grep -q '$TOKEN' '$tmp/auth.log'"
stop "$PID"

printf '%s\n' "$TOKEN" >"$tmp/token"
chmod 600 "$tmp/token"
GRANMIXD_TOKEN=another-token-0123456789 start authfile --token-file "$tmp/token" && F=http://127.0.0.1:$PORT
c1=$(req f_ok -H "Authorization: Bearer $TOKEN" "$F/v1/version")
c2=$(req f_env -H "Authorization: Bearer another-token-0123456789" "$F/v1/version")
check "--token-file (trailing newline ignored) wins over GRANMIXD_TOKEN" test "$c1" = 200 -a "$c2" = 401
stop "$PID"
bad_tokens=1
printf 'short\n' >"$tmp/short"
"$GM_BIN/granmixd" --port 0 --token-file "$tmp/short" 2>"$tmp/short.log"
[ $? = 2 ] && grep -q '16 to 512' "$tmp/short.log" || bad_tokens=0
"$GM_BIN/granmixd" --port 0 --token-file "$tmp/does-not-exist" 2>/dev/null
[ $? = 2 ] || bad_tokens=0
GRANMIXD_TOKEN='has space in it 0123456789' "$GM_BIN/granmixd" --port 0 2>/dev/null
[ $? = 2 ] || bad_tokens=0
printf '%s\n' "$TOKEN" >"$tmp/open-token"
chmod 644 "$tmp/open-token"
start openfile --token-file "$tmp/open-token" && stop "$PID"
grep -q 'readable by others' "$tmp/openfile.log" || bad_tokens=0
check "bad tokens exit 2 (too short, no file, a space); a world-readable file warns" test $bad_tokens = 1

# ---- slow-loris --------------------------------------------------------------------------
# Default limits (128 connections per address, 512 in all, 30 s to send a
# request), an idle timeout of 3 s: 200 trickling heads from 127.0.0.2, 100
# idle sockets from 127.0.0.3, 50 trickling bodies from 127.0.0.4, for 6 s,
# while a healthy client on 127.0.0.1 is timed.
start loris --timeout 3 && P=$PORT
"$PY" "$HTTP/hostile.py" slowloris "$P" 6 "$tmp/example.json" >"$tmp/loris.b"
check "slow-loris: every healthy /healthz and POST /v1/msd answered 200, promptly" js loris "
d['healthy']['probes'] >= 20 and not d['healthy']['failures'] and
not d['healthy']['post_failures'] and d['healthy']['p50_ms'] < 100 and
d['healthy']['max_ms'] < 2000 and d['healthy']['post_max_ms'] < 2000"
check "slow-loris: one address holds at most its limit (128 + headroom 24), the rest closed" js loris "
d['trickle']['connected'] == 200 and 128 <= d['trickle']['open_at_end'] <= 152 and
d['trickle']['closed_silently'] >= 48"
check "slow-loris: idle sockets are closed after --timeout" js loris "d['idle']['open_at_end'] == 0"
check "slow-loris: trickling bodies are held, not answered, and cost no computation" js loris "
d['slowbody']['open_at_end'] == 50 and not d['slowbody']['answered']"
stop "$PID"
check "slow-loris: the server exits 0 on SIGTERM afterwards" test $? = 0

# The request deadline: with --request-seconds 2 (and an idle timeout of a
# minute), every slow socket is closed within the run.
start deadline --timeout 60 --request-seconds 2 && P=$PORT
"$PY" "$HTTP/hostile.py" slowloris "$P" 6 "$tmp/example.json" >"$tmp/deadline.b"
check "--request-seconds 2: trickled heads, idle sockets and trickled bodies all closed" js deadline "
all(d[k]['open_at_end'] == 0 and d[k]['closed_silently'] == d[k]['connected'] for k in
    ('trickle', 'idle', 'slowbody')) and d['trickle']['connected'] == 200"
check "--request-seconds 2: the healthy client was served all along" js deadline "
d['healthy']['probes'] >= 20 and not d['healthy']['failures'] and not d['healthy']['post_failures']"
check "--request-seconds: the log counts the connections closed" \
    grep -q 'connection(s) that took longer than --request-seconds 2' "$tmp/deadline.log"
stop "$PID"

# ---- global limit --------------------------------------------------------------------------
# --max-connections 40: served up to 40, answered 503 up to 40 + headroom
# 13 = 53 (libmicrohttpd's own limit); past that a new connection waits in
# the kernel's accept queue until a slot frees - here by the request
# deadline, the idle timeout being a minute.
start flood --max-connections 40 --per-ip-connections 20 --timeout 60 --request-seconds 2 && P=$PORT
"$PY" "$HTTP/hostile.py" flood "$P" 3 15 >"$tmp/flood.b"
check "global limit: 45 held of 40, a new client gets a prompt 503 problem; 200 once freed" js flood "
d['held'] == 45 and d['full_status'] == 503 and d['full_ms'] < 1000 and
d['full_body']['type'] == '/problems/overloaded' and d['after_status'] == 200"
"$PY" "$HTTP/hostile.py" flood "$P" 4 20 8 >"$tmp/flood2.b"
check "global limit: 80 held (past 53), a new client is served once the deadline frees slots" js flood2 "
d['full_status'] in (200, 503) and d['full_ms'] < 4000 and d['after_status'] == 200"
stop "$PID"

# ---- header and body size limits -----------------------------------------------------------
start limits && P=$PORT
"$PY" "$HTTP/hostile.py" limits "$P" >"$tmp/limits.b"
check "a 200 kB request line is refused (414) and the connection closed" js limits "
d['long_request_line']['status'].startswith('HTTP/1.1 414') and d['long_request_line']['closed']"
check "20 000 headers are refused (431) and the connection closed" js limits "
d['many_headers']['status'].startswith('HTTP/1.1 431') and d['many_headers']['closed']"
check "Content-Length over --max-body: 413 problem before the body is sent" js limits "
d['length_over_limit']['status'].startswith('HTTP/1.1 413') and d['length_over_limit']['problem']
and d['length_over_limit']['seconds'] < 1 and d['length_over_limit']['closed']"
check "Content-Length of 2^64, and Expect: 100-continue over the limit: 413, no 100 Continue" js limits "
d['length_absurd']['status'].startswith('HTTP/1.1 413') and
d['expect_over_limit']['status'].startswith('HTTP/1.1 413')"
check "a chunked body over the limit: 413 problem" js limits "
d['chunked_over_limit']['status'].startswith('HTTP/1.1 413') and d['chunked_over_limit']['problem']"
check "the server answers /healthz after all of it" js limits "d['healthy_after'] == 200"
stop "$PID"

# ---- the compute budget -------------------------------------------------------------------------
# Refused before it runs: work that the request itself says is too much.
start budget --workers 2 --compute-seconds 1 && P=$PORT
B=http://127.0.0.1:$PORT
BUDGET_PID=$PID
"$PY" - "$tmp" <<'EOF'
import json, sys
tmp = sys.argv[1]
base = {'species': [{'mass': 1, 'diameter': 1, 'density': 0.01}, {'mass': 4, 'diameter': 1.5, 'density': 0.005}],
        'restitution': {'normal': 0.8, 'tangential': 0.4}}
def put(name, value):
    with open(f'{tmp}/{name}.json', 'w') as f:
        json.dump(value, f)
put('sim_big', dict(base, times=[0, 1e4], simulation={'particles': 2000000, 'replicas': 64}))
put('sweep_big', {'endpoint': 'diffusion', 'base': base,
                  'axes': [{'path': '/restitution/normal', 'from': 0, 'to': 1, 'points': 101},
                           {'path': '/restitution/tangential', 'from': -1, 'to': 1, 'points': 101}]})
put('times_big', dict(base, times={'from': 1, 'to': 2, 'points': 100001}))
put('values_big', {'species': [{'mass': 1 + i, 'diameter': 1, 'density': 1e-5} for i in range(256)],
                   'restitution': {'normal': 0.5, 'tangential': 0.5},
                   'times': {'from': 1, 'to': 1e6, 'points': 100000}})
put('species_big', {'species': [{'mass': 1, 'diameter': 1, 'density': 1e-6}] * 257,
                    'restitution': {'normal': 0.5, 'tangential': 0.5}})
# 32 species from given temperatures at tolerance 1e-13: seconds of ODE work
sp = [{'mass': 1 + i, 'diameter': 1 + 0.01 * i, 'density': 1e-4, 'T_tr': 1 + 0.1 * i, 'T_rot': 2}
      for i in range(32)]
put('slow', {'species': sp, 'restitution': {'normal': 0.5, 'tangential': 0.5}, 'start': 'given',
             'tolerance': 1e-13, 'times': {'from': 0.01, 'to': 1e6, 'points': 2000}})
put('slow_sweep', {'endpoint': 'msd', 'continuation': False,
                   'base': {'species': sp, 'restitution': {'normal': 0.5, 'tangential': 0.5},
                            'start': 'given', 'tolerance': 1e-12, 'times': [1, 10, 100]},
                   'axes': [{'path': '/restitution/normal', 'from': 0.1, 'to': 0.9, 'points': 50}]})
EOF
refused=1
for c in "sim_big 422 simulate" "sweep_big 422 sweep" "times_big 422 msd" "values_big 422 msd" \
         "species_big 422 temperatures"; do
    set -- $c
    t0=$(date +%s%N)
    code=$(req "r_$1" -H 'Content-Type: application/json' --data-binary @"$tmp/$1.json" "$B/v1/$3")
    ms=$(( ($(date +%s%N) - t0) / 1000000 ))
    if [ "$code" != "$2" ] || ! js "r_$1" "d['status'] == $2" || [ "$ms" -gt 1000 ]; then
        refused=0
        echo "#   $1: $code in $ms ms: $(head -c 200 "$tmp/r_$1.b")"
    fi
done
check "too much work is refused up front (422 in < 1 s): simulation, sweep grid, times, values, species" \
    test $refused = 1

# Stopped: a computation past the budget is answered 503 and then costs nothing.
t0=$(date +%s%N)
code=$(req slow -H 'Content-Type: application/json' --data-binary @"$tmp/slow.json" "$B/v1/msd")
ms=$(( ($(date +%s%N) - t0) / 1000000 ))
c0=$(cpu_ticks "$PID")
sleep 1
c1=$(cpu_ticks "$PID")
t_stopped() {
    is_problem slow 503 budget-exceeded && [ "$ms" -lt 3000 ] && [ $((c1 - c0)) -le 10 ]
}
check "past --compute-seconds 1: 503 budget-exceeded in $ms ms, then $((c1 - c0)) CPU ticks in 1 s" t_stopped

# Four at once on two workers: all stopped, in two budgets' time.
t0=$(date +%s%N)
for i in 1 2 3 4; do
    curl -s -m 30 -o "$tmp/slow$i.b" -w '%{http_code}' -H 'Content-Type: application/json' --data-binary @"$tmp/slow.json" "$B/v1/msd" \
        >"$tmp/slow$i.code" &
    helpers+=($!)
done
wait "${helpers[@]}" 2>/dev/null
helpers=()
ms=$(( ($(date +%s%N) - t0) / 1000000 ))
c0=$(cpu_ticks "$PID")
sleep 1
c1=$(cpu_ticks "$PID")
all503=1
for i in 1 2 3 4; do [ "$(cat "$tmp/slow$i.code")" = 503 ] || all503=0; done
check "4 slow requests on 2 workers: all 503 in $ms ms (< 5 s), then $((c1 - c0)) CPU ticks in 1 s" \
    test $all503 = 1 -a "$ms" -lt 5000 -a $((c1 - c0)) -le 10
code=$(req slow_sweep -H 'Content-Type: application/json' --data-binary @"$tmp/slow_sweep.json" "$B/v1/sweep")
check "a sweep past the budget ends: 200, its last points 503 budget-exceeded, not computed" js slow_sweep "
len(d['points']) == 50 and 'error' in d['points'][-1] and
d['points'][-1]['error']['status'] == 503 and
d['points'][-1]['error']['type'] == '/problems/budget-exceeded'"
# The deadline is the request's, not the computation's: a computation
# longer than --request-seconds is answered.
start deadline2 --request-seconds 1 --compute-seconds 2.5 && D=http://127.0.0.1:$PORT
code=$(req long -H 'Content-Type: application/json' --data-binary @"$tmp/slow.json" "$D/v1/msd")
check "--request-seconds 1 does not cut a 2.5 s computation: its 503 budget-exceeded is sent" \
    is_problem long 503 budget-exceeded
stop "$PID"
c2=$(req hz_after "$B/healthz")
check "the server is idle and healthy after the budget tests" test "$c2" = 200
stop "$BUDGET_PID"
check "and exits 0 on SIGTERM" test $? = 0

check "no sanitizer report or library panic in any server log" \
    bash -c "! grep -l -E 'Sanitizer|runtime error:|MHD_PANIC|Fatal error' '$tmp'/*.log"

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
