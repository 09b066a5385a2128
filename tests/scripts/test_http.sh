#!/usr/bin/env bash
# granmixd over real HTTP: starts bin/granmixd (from $GM_BIN) on free loopback
# ports and checks every endpoint, every error class, the limits, the
# request-smuggling shapes, CORS, CSV, request ids, the access log,
# concurrent clients and graceful shutdown.  Each check prints "ok - ..." or
# "not ok - ..."; the last line is "N passed, M failed"; exit 1 on any
# failure.  Every server started here is killed on exit.
set -u

. "$(dirname "$0")/../http/harness.sh"

js() { "$PY" "$HTTP/jcheck.py" "$tmp/$1.b" "$2"; }

# is_problem NAME STATUS SLUG: a problem document with that status and type.
is_problem() {
    [ "$(hdr "$1" Content-Type)" = "application/problem+json" ] &&
        js "$1" "d['status'] == $2 and d['type'] == '/problems/$3' and isinstance(d['detail'], str) and isinstance(d['errors'], list) and 'title' in d"
}

raw() { "$PY" "$HTTP/raw.py" "$@"; }

for f in granmixd granmix; do
    if [ ! -x "$GM_BIN/$f" ]; then
        echo "not ok - $GM_BIN/$f is missing: build first (make)"
        echo "0 passed, 1 failed"
        exit 1
    fi
done

# ---- the main server -------------------------------------------------------
start main || { echo "0 passed, 1 failed"; exit 1; }
MAIN=$PORT
MAIN_PID=$PID
U=http://127.0.0.1:$MAIN
check "start-up line names the chosen port" test "$MAIN" -gt 0

code=$(req health "$U/healthz")
check "GET /healthz is 200 {\"status\":\"ok\"} as JSON" \
    test "$code" = 200 -a "$(cat "$tmp/health.b")" = '{"status":"ok"}' \
    -a "$(hdr health Content-Type)" = application/json

version=$("$GM_BIN/granmix" --version | awk '{print $NF}')
code=$(req version "$U/v1/version")
check "GET /v1/version names granmix, the API and the libraries" \
    js version "d['version'] == '$version' and d['api'] == 'v1' and all(isinstance(d[k], str) and d[k] for k in ('microhttpd', 'gsl', 'cjson'))"

code=$(req openapi "$U/openapi.json")
check "GET /openapi.json serves api/openapi.json byte for byte" \
    cmp -s "$tmp/openapi.b" "$root/api/openapi.json"

name="OpenAPI examples: each documented status and response; HCS answers equal the mpmath reference"
if "$PY" "$HTTP/openapi_check.py" "$MAIN" "$root/api/openapi.json" 2>"$tmp/openapi_check.err"; then
    ok "$name"
else
    not_ok "$name"
    tail -n 20 "$tmp/openapi_check.err" | sed 's/^/#   /'
fi

code=$(req example "$U/v1/example")
check "GET /v1/example is the Fig. 1 ternary mixture" js example "
[s['mass'] for s in d['species']] == [1, 100, 500] and
all(math.isclose(s['diameter'], s['mass'] ** (1/3), rel_tol=1e-15) for s in d['species']) and
all(s['density'] == 0.001 and s['inertia'] == 0.4 for s in d['species']) and
d['restitution'] == {'normal': 0.5, 'tangential': 0.5} and
d['times'] == {'from': 0.01, 'to': 1e6, 'points': 50, 'spacing': 'log'}"

# The README's pipe, with the JSON Content-Type it asks for.
curl -s "$U/v1/example" | curl -s -D "$tmp/msd.h" -o "$tmp/msd.b" -H 'Content-Type: application/json' --data-binary @- "$U/v1/msd" >/dev/null
check "curl /v1/example | curl -H 'Content-Type: application/json' --data-binary @- /v1/msd gives 3 MSD series of 50 times" js msd "
len(d['species']) == 3 and all(len(s['msd']) == 50 for s in d['species']) and
len(d['msd_total']) == 50 and len(d['times']) == 50 and d['meta']['endpoint'] == 'msd'"

code1=$(req temps -H 'Content-Type: application/json' --data-binary @"$tmp/example.b" "$U/v1/temperatures")
code2=$(req diff -H 'Content-Type: application/json' --data-binary @"$tmp/example.b" "$U/v1/diffusion")
t1() {
    js temps "all(len(s['T_tr_series']) == 50 for s in d['species']) and d['tau0'] > 0" &&
    js diff "all(len(s['D_series']) == 50 and len(s['tau_v_series']) == 50 for s in d['species'])"
}
check "POST /v1/temperatures and /v1/diffusion give their series" t1

# The CLI prints exactly the body the server sends, for answers and problems.
parity=1
cp "$tmp/example.b" "$tmp/case_example.json"
printf '{"species":[{"mass":-1,"diameter":1,"density":0.1}],"restitution":{"normal":2,"tangential":0}}' \
    >"$tmp/case_bad.json"
for f in "$tmp/case_example.json" "$tmp/case_bad.json" "$root"/tests/cases/*.json; do
    [ -f "$f" ] || continue
    for ep in temperatures diffusion msd; do
        "$GM_BIN/granmix" "$ep" "$f" >"$tmp/cli.out" 2>/dev/null
        curl -s --data-binary @"$f" -H 'Content-Type: application/json' "$U/v1/$ep" >"$tmp/srv.out"
        if ! cmp -s "$tmp/cli.out" "$tmp/srv.out"; then
            parity=0
            why="$(wc -c <"$tmp/cli.out") vs $(wc -c <"$tmp/srv.out") bytes"
            cmp -s "$tmp/cli.out" <(cat "$tmp/srv.out"; echo) && why="the CLI adds a newline"
            echo "#   differs: granmix $ep $(basename "$f"): $why"
        fi
        "$GM_BIN/granmix" --csv "$ep" "$f" >"$tmp/cli.out" 2>/dev/null
        curl -s -H 'Content-Type: application/json' --data-binary @"$f" -H 'Accept: text/csv' "$U/v1/$ep" >"$tmp/srv.out"
        if ! cmp -s "$tmp/cli.out" "$tmp/srv.out"; then
            parity=0
            echo "#   differs: granmix --csv $ep $(basename "$f")"
        fi
    done
done
check "CLI and server give identical bytes (JSON, CSV, problems)" test $parity = 1

code=$(req csv -H 'Accept: text/csv' -H 'Content-Type: application/json' --data-binary @"$tmp/example.b" "$U/v1/msd")
check "Accept: text/csv gives the MSD table" test "$code" = 200 \
    -a "$(head -1 "$tmp/csv.b")" = 't,msd[small],msd[medium],msd[large],msd_total' \
    -a "$(wc -l <"$tmp/csv.b")" -ge 50 -a "$(hdr csv Content-Type | cut -d';' -f1)" = text/csv

c1=$(req q1 -H 'Accept: text/csv;q=0.5, application/json' -H 'Content-Type: application/json' --data-binary @"$tmp/example.b" "$U/v1/msd")
c2=$(req q2 -H 'Accept: application/json;q=0, text/*' -H 'Content-Type: application/json' --data-binary @"$tmp/example.b" "$U/v1/msd")
c3=$(req q3 -H 'Accept: */*' -H 'Content-Type: application/json' --data-binary @"$tmp/example.b" "$U/v1/msd")
check "Accept q-values choose JSON or CSV" \
    test "$(hdr q1 Content-Type)" = application/json -a "$(hdr q2 Content-Type | cut -d';' -f1)" = text/csv \
    -a "$(hdr q3 Content-Type)" = application/json

c1=$(req n406a -H 'Accept: text/html' -H 'Content-Type: application/json' --data-binary @"$tmp/example.b" "$U/v1/msd")
c2=$(req n406b -H 'Accept: text/csv' "$U/healthz")
t2() {
    is_problem n406a 406 not-acceptable && is_problem n406b 406 not-acceptable
}
check "406 for an Accept nothing matches (POST and GET)" t2

c1=$(req n404 "$U/nowhere")
c2=$(req n404b -H 'Content-Type: application/json' --data-binary '{}' "$U/v1/nothing")
c3=$(req n404c "$U/v1/msd/")
t3() {
    is_problem n404 404 not-found && is_problem n404b 404 not-found && is_problem n404c 404 not-found
}
check "404 problem for unknown paths" t3

c1=$(req n405a -X POST "$U/healthz")
c2=$(req n405b "$U/v1/msd")
c3=$(req n405c -X DELETE "$U/v1/diffusion")
t4() {
    is_problem n405a 405 method-not-allowed && test "$(hdr n405a Allow)" = "GET, HEAD, OPTIONS" &&
    is_problem n405b 405 method-not-allowed && test "$(hdr n405b Allow)" = "POST, OPTIONS" &&
    is_problem n405c 405 method-not-allowed
}
check "405 problem with Allow for a wrong method" t4

code=$(curl -s -m 5 -I -o "$tmp/head.h" -w '%{http_code}' "$U/healthz")
c2=$(req options -X OPTIONS "$U/v1/msd")
check "HEAD is 200 without a body; OPTIONS is 204 with Allow" \
    test "$code" = 200 -a "$c2" = 204 -a "$(hdr options Allow)" = "POST, OPTIONS" -a ! -s "$tmp/options.b"

c1=$(req n400a -H 'Content-Type: application/json' --data-binary '{"species": [' "$U/v1/msd")
c2=$(req n400b -H 'Content-Type: application/json' --data-binary '{"species":[{"mass":1,"diameter":1,"density":1e-3}],"restitution":{"normal":1,"tangential":1},"colour":1}' "$U/v1/temperatures")
c3=$(req n400c -X POST "$U/v1/diffusion")
t5() {
    is_problem n400a 400 invalid-json && is_problem n400b 400 invalid-request &&
    js n400b "any(e['pointer'] == '/colour' for e in d['errors'])" && test "$c3" = 400
}
check "400 problems: not JSON, unknown field, empty body" t5

code=$(req n422 -H 'Content-Type: application/json' --data-binary '{"species":[{"mass":-1,"diameter":1,"density":1e-3}],"restitution":{"normal":0.5,"tangential":0.5}}' "$U/v1/temperatures")
t6() {
    is_problem n422 422 unprocessable && js n422 "d['errors'][0]['pointer'] == '/species/0/mass'"
}
check "422 problem naming the field by JSON Pointer" t6

# Only JSON bodies: the types a cross-site page can send without a
# preflight (text/plain, the two form types, none) are refused.
c1=$(req n415 -H 'Content-Type: text/plain' --data-binary @"$tmp/example.b" "$U/v1/msd")
c2=$(req ct1 -H 'Content-Type: application/json; charset=utf-8' --data-binary @"$tmp/example.b" "$U/v1/msd")
c3=$(req ct2 -H 'Content-Type: application/vnd.granmix+json' --data-binary @"$tmp/example.b" "$U/v1/msd")
c4=$(req n415f -d @"$tmp/example.b" "$U/v1/msd")
c5=$(req n415m -F "x=@$tmp/example.b" "$U/v1/msd")
printf 'POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\nContent-Length: %s\r\n\r\n' \
    "$(wc -c <"$tmp/example.b")" | cat - "$tmp/example.b" | raw "$MAIN" >"$tmp/noct.out"
t7() {
    is_problem n415 415 unsupported-media-type && test "$c2" = 200 -a "$c3" = 200 &&
    is_problem n415f 415 unsupported-media-type && is_problem n415m 415 unsupported-media-type &&
    head -1 "$tmp/noct.out" | grep -q '^HTTP/1.1 415'
}
check "415 for text/plain, form, multipart and no Content-Type; JSON types accepted" t7

# Only our hosts (DNS rebinding): loopback names by default, others 421.
c1=$(req h421 -H 'Host: evil.example' "$U/v1/version")
c2=$(req h421p -H 'Host: evil.example:8080' -H 'Content-Type: application/json' --data-binary @"$tmp/example.b" "$U/v1/msd")
c3=$(req hlo -H "Host: localhost:$MAIN" "$U/v1/version")
c4=$(req hv6 -H "Host: [::1]:$MAIN" "$U/v1/version")
t421() {
    is_problem h421 421 misdirected-request && is_problem h421p 421 misdirected-request &&
    test "$c3" = 200 -a "$c4" = 200
}
check "421 for a Host that is not loopback; localhost and [::1] served" t421

head -c 5000000 /dev/zero | tr '\0' ' ' >"$tmp/big.json"
code=$(req n413 --data-binary @"$tmp/big.json" -H 'Content-Type: application/json' "$U/v1/msd")
check "413 for a body over the default 4 MiB limit" is_problem n413 413 payload-too-large

# Request smuggling shapes: 400, the connection closed, the smuggled
# request never answered.
smuggle() {
    printf "$1" | raw "$MAIN" --wait 1 >"$tmp/smuggle.out"
    [ "$(grep -ao 'HTTP/1\.1 [0-9][0-9][0-9] ' "$tmp/smuggle.out" | wc -l)" = 1 ] &&
        head -1 "$tmp/smuggle.out" | grep -q '^HTTP/1.1 400' &&
        grep -q '/problems/bad-request' "$tmp/smuggle.out" &&
        grep -qi '^Connection: close' "$tmp/smuggle.out"
}
G='GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n'
check "smuggling: two different Content-Length headers" \
    smuggle "POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 2\r\nContent-Length: 41\r\n\r\n{}$G"
check "smuggling: Content-Length with Transfer-Encoding: chunked" \
    smuggle "POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 5\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n$G"
t8() {
    smuggle "POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nTransfer-Encoding: chunked\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n$G" &&
    smuggle "POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nTransfer-Encoding: gzip, chunked\r\n\r\n0\r\n\r\n$G"
}
check "smuggling: Transfer-Encoding twice, or not chunked" t8

printf 'GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\nGET /v1/version?x=1 HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n' |
    raw "$MAIN" >"$tmp/keepalive.out"
check "keep-alive: two pipelined requests, two answers" \
    test "$(grep -ao 'HTTP/1\.1 200 ' "$tmp/keepalive.out" | wc -l)" = 2

"$PY" -c "
import sys
body = b'{\"species\": [' + b' ' * 2000000 + b'{\"mass\": 1, \"diameter\": 1, \"density\": 0.001}], \"restitution\": {\"normal\": 0.5, \"tangential\": 0.5}, \"times\": [1, 2]}'
out = b'POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n'
for i in range(0, len(body), 7000):
    c = body[i:i + 7000]
    out += b'%x\r\n' % len(c) + c + b'\r\n'
sys.stdout.buffer.write(out + b'0\r\n\r\n')" >"$tmp/chunked.bin"
raw "$MAIN" <"$tmp/chunked.bin" >"$tmp/chunked.out"
check "a chunked body of 2 MB in 7 kB chunks is read whole" \
    grep -q '"msd_total":\[' "$tmp/chunked.out"

c1=$(req rid1 -H 'X-Request-ID: trace-42.abc' "$U/healthz")
c2=$(req rid2 -H "X-Request-ID: $(head -c 129 /dev/zero | tr '\0' a)" "$U/healthz")
c3=$(req rid3 -H 'X-Request-ID: has space' "$U/healthz")
c4=$(req rid4 "$U/healthz")
r2=$(hdr rid2 X-Request-ID) r3=$(hdr rid3 X-Request-ID) r4=$(hdr rid4 X-Request-ID)
t9() {
    test "$(hdr rid1 X-Request-ID)" = trace-42.abc &&
    echo "$r2 $r3 $r4" | grep -Eq '^[0-9a-f]{32} [0-9a-f]{32} [0-9a-f]{32}$' &&
    test "$r2" != "$r3" -a "$r3" != "$r4"
}
check "X-Request-ID: a sane one echoed, others replaced by 32 hex digits" t9

nosniff=1
for n in health version n404 n405a n406a n413 n415 n422 csv options; do
    [ "$(hdr $n X-Content-Type-Options)" = nosniff ] || { nosniff=0; echo "#   no nosniff on $n"; }
done
check "X-Content-Type-Options: nosniff on every response" test $nosniff = 1

sleep 0.2
grep '"request_id":"trace-42.abc"' "$tmp/main.log" | tail -1 >"$tmp/logline.b"
check "access log: one JSON line with method, path, status, bytes, us, request id" js logline "
d['method'] == 'GET' and d['path'] == '/healthz' and d['status'] == 200 and d['bytes'] == 16 and
isinstance(d['us'], int) and d['us'] >= 0 and d['remote'] == '127.0.0.1' and d['ts'].endswith('Z')"

# UTF-8 in the path is logged as the characters it is; invalid bytes and
# controls escaped, the line still JSON.
curl -s -o /dev/null -H 'X-Request-ID: utf8-path' "$U/caf%C3%A9/%E2%82%AC"
printf 'GET /bad\xff\x01 HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Request-ID: bad-bytes\r\nConnection: close\r\n\r\n' |
    raw "$MAIN" >/dev/null
sleep 0.2
grep '"request_id":"utf8-path"' "$tmp/main.log" | tail -1 >"$tmp/logutf8.b"
grep '"request_id":"bad-bytes"' "$tmp/main.log" | tail -1 >"$tmp/logbad.b"
check "access log: a UTF-8 path logged as UTF-8 (/café/€), invalid bytes as U+FFFD" eval '
js logutf8 "d[\"path\"] == \"/caf\u00e9/\u20ac\"" && grep -q "/café/€" "$tmp/logutf8.b" &&
js logbad "d[\"path\"] == \"/bad\ufffd\x01\""'

# 20 clients at once, each with its own mixture: each gets its own answer.
for i in $(seq 20); do
    m=$((i * 3))
    printf '{"species":[{"mass":1,"diameter":1,"density":0.001},{"mass":%d,"diameter":2,"density":0.001}],"restitution":{"normal":0.7,"tangential":0.2},"times":[0.5,5,50]}' \
        "$m" >"$tmp/par$i.json"
    "$GM_BIN/granmix" msd "$tmp/par$i.json" >"$tmp/par$i.cli" 2>/dev/null
done
for i in $(seq 20); do
    curl -s -m 30 -H 'Content-Type: application/json' --data-binary @"$tmp/par$i.json" "$U/v1/msd" >"$tmp/par$i.srv" &
    helpers+=($!)
done
wait "${helpers[@]}" 2>/dev/null
helpers=()
same=1
for i in $(seq 20); do
    cmp -s <(tr -d '\n' <"$tmp/par$i.cli") <(tr -d '\n' <"$tmp/par$i.srv") || same=0
done
check "20 concurrent clients each get the answer to their own request" test $same = 1

code=$(req corsoff -H 'Origin: https://app.example' "$U/healthz")
check "CORS off by default: no Access-Control-* and no Vary" \
    test -z "$(hdr corsoff Access-Control-Allow-Origin)" -a -z "$(hdr corsoff Vary)"

printf 'HELLO WORLD\r\n\r\n\x00\x01\x02garbage' | raw "$MAIN" --wait 1 >/dev/null
"$PY" -c "import sys; sys.stdout.write('GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: ' + 'a' * 100000 + '\r\n\r\n')" |
    raw "$MAIN" --wait 1 >"$tmp/bighead.out"
code=$(req after "$U/healthz")
t10() {
    test "$code" = 200 && head -1 "$tmp/bighead.out" | grep -q '^HTTP/1.1 431'
}
check "garbage and oversized headers are refused; the server still answers" t10

check "--help documents the flags and their GRANMIXD_* variables" bash -c "
h=\$('$GM_BIN/granmixd' --help) || exit 1
for v in BIND PORT THREADS WORKERS MAX_CONNECTIONS PER_IP_CONNECTIONS MAX_INFLIGHT TIMEOUT \
         MAX_BODY MAX_MEMORY COMPUTE_SECONDS CORS_ORIGINS; do
    echo \"\$h\" | grep -q GRANMIXD_\$v || { echo \"# no GRANMIXD_\$v\"; exit 1; }
done
echo \"\$h\" | grep -q -- '--bind' && echo \"\$h\" | grep -q -- '--port' &&
[ \"\$('$GM_BIN/granmixd' --version)\" = 'granmixd $version' ]"

bad_cfg=1
"$GM_BIN/granmixd" --port 70000 2>/dev/null && bad_cfg=0
[ $? = 2 ] || bad_cfg=0
"$GM_BIN/granmixd" --no-such-flag 2>/dev/null
[ $? = 2 ] || bad_cfg=0
GRANMIXD_MAX_BODY=lots "$GM_BIN/granmixd" 2>/dev/null
[ $? = 2 ] || bad_cfg=0
"$GM_BIN/granmixd" --port "$MAIN" 2>"$tmp/inuse.log"
[ $? = 1 ] && grep -q "cannot listen" "$tmp/inuse.log" || bad_cfg=0
check "bad options exit 2; a port in use exits 1 with a message" test $bad_cfg = 1

# ---- CORS, by flags and by environment ----------------------------------------------
start cors --cors-origin https://app.example,https://b.example --cors-origin http://localhost:3000 &&
    C=http://127.0.0.1:$PORT
c1=$(req cors1 -H 'Origin: https://app.example' "$C/v1/version")
c2=$(req cors2 -H 'Origin: https://evil.example' "$C/v1/version")
c3=$(req cors3 -H 'Origin: http://localhost:3000' -H 'Content-Type: application/json' --data-binary @"$tmp/example.b" "$C/v1/msd")
check "CORS on: allowed origins echoed with Vary: Origin, others not" \
    test "$(hdr cors1 Access-Control-Allow-Origin)" = https://app.example \
    -a "$(hdr cors1 Vary)" = Origin -a -z "$(hdr cors2 Access-Control-Allow-Origin)" \
    -a "$(hdr cors2 Vary)" = Origin -a "$(hdr cors3 Access-Control-Allow-Origin)" = http://localhost:3000 \
    -a "$c3" = 200
code=$(req pre -X OPTIONS -H 'Origin: https://b.example' -H 'Access-Control-Request-Method: POST' \
    -H 'Access-Control-Request-Headers: content-type' "$C/v1/diffusion")
t11() {
    test "$code" = 204 -a "$(hdr pre Access-Control-Allow-Origin)" = https://b.example \
    -a "$(hdr pre Access-Control-Allow-Methods)" = POST -a "$(hdr pre Access-Control-Max-Age)" = 600 &&
    hdr pre Access-Control-Allow-Headers | grep -qi content-type
}
check "CORS preflight: 204 with Allow-Methods, Allow-Headers, Max-Age" t11
stop "$PID"

GRANMIXD_CORS_ORIGINS='*' GRANMIXD_MAX_BODY=256 start env && E=http://127.0.0.1:$PORT
c1=$(req env1 -H 'Origin: https://anywhere.example' "$E/healthz")
c2=$(req env2 --data-binary @"$tmp/example.b" -H 'Content-Type: application/json' "$E/v1/msd")
t12() {
    test "$(hdr env1 Access-Control-Allow-Origin)" = '*' && is_problem env2 413 payload-too-large
}
check "environment: GRANMIXD_CORS_ORIGINS=* and GRANMIXD_MAX_BODY=256 apply" t12
stop "$PID"

start memory --max-memory 64k && P=$PORT
{ cat "$tmp/example.b"; head -c 70000 /dev/zero | tr '\0' ' '; } >"$tmp/padded.json"
c1=$(req mem1 -H 'Content-Type: application/json' --data-binary @"$tmp/example.b" "http://127.0.0.1:$P/v1/msd")
c2=$(req mem2 -H 'Content-Type: application/json' --data-binary @"$tmp/padded.json" "http://127.0.0.1:$P/v1/msd")
c3=$(req mem3 -H 'Transfer-Encoding: chunked' -H 'Content-Type: application/json' --data-binary @"$tmp/padded.json" "http://127.0.0.1:$P/v1/msd")
t_memory() {
    test "$c1" = 200 && is_problem mem2 503 overloaded && is_problem mem3 503 overloaded &&
        js mem2 "'max-memory' in d['detail']"
}
check "503 overloaded past --max-memory (by Content-Length and by chunks)" t_memory
stop "$PID"

# ---- limits: connections, per address, computations in flight -------------------------
start conns --max-connections 1 --timeout 5 && P=$PORT
"$PY" "$HTTP/hold.py" "$P" 1 10 "$tmp/held1" < <(sleep 10) &
helpers+=($!)
for _ in $(seq 100); do [ -f "$tmp/held1" ] && break; sleep 0.05; done
code=$(req n503c "http://127.0.0.1:$P/healthz")
kill "${helpers[@]}" 2>/dev/null
wait "${helpers[@]}" 2>/dev/null
helpers=()
sleep 0.3
c2=$(req after503 "http://127.0.0.1:$P/healthz")
t13() {
    is_problem n503c 503 overloaded && test "$(hdr n503c Retry-After)" = 1 -a "$c2" = 200
}
check "503 overloaded with Retry-After past --max-connections; served again after" t13
stop "$PID"

start perip --per-ip-connections 2 && P=$PORT
"$PY" "$HTTP/hold.py" "$P" 2 10 "$tmp/held2" < <(sleep 10) &
helpers+=($!)
for _ in $(seq 100); do [ -f "$tmp/held2" ] && break; sleep 0.05; done
code=$(req n503ip "http://127.0.0.1:$P/healthz")
kill "${helpers[@]}" 2>/dev/null
wait "${helpers[@]}" 2>/dev/null
helpers=()
t14() {
    is_problem n503ip 503 overloaded && js n503ip "'address' in d['detail']"
}
check "503 overloaded past --per-ip-connections" t14
stop "$PID"

# A computation that runs into its budget: 32 species from given
# temperatures at tolerance 1e-13 on 2000 times (about 8 s unbounded).
"$PY" -c "
import json
sp = [{'mass': 1 + i, 'diameter': 1 + 0.01 * i, 'density': 1e-4, 'T_tr': 1 + 0.1 * i, 'T_rot': 2} for i in range(32)]
print(json.dumps({'species': sp, 'restitution': {'normal': 0.5, 'tangential': 0.5}, 'start': 'given',
                  'tolerance': 1e-13, 'times': {'from': 0.01, 'to': 1e6, 'points': 2000}}))" >"$tmp/slow.json"
start inflight --workers 1 --max-inflight 1 --compute-seconds 2 && P=$PORT
t0=$(date +%s.%N)
curl -s -m 30 -o "$tmp/slow.b" -D "$tmp/slow.h" -H 'Content-Type: application/json' --data-binary @"$tmp/slow.json" "http://127.0.0.1:$P/v1/msd" &
helpers+=($!)
sleep 0.4
code=$(req n503f -H 'Content-Type: application/json' --data-binary @"$tmp/example.b" "http://127.0.0.1:$P/v1/msd")
c2=$(req hz "http://127.0.0.1:$P/healthz")
wait "${helpers[@]}"
helpers=()
t1=$(date +%s.%N)
t15() {
    is_problem n503f 503 overloaded && test "$c2" = 200
}
check "503 overloaded past --max-inflight while /healthz stays served" t15
t16() {
    is_problem slow 503 budget-exceeded && "$PY" -c "import sys; sys.exit(not ($t1 - $t0 < 10))"
}
check "503 budget-exceeded past --compute-seconds, in bounded time" t16
stop "$PID"

start idle --timeout 1 && P=$PORT
"$PY" -c "
import socket, sys, time
s = socket.create_connection(('127.0.0.1', $P))
s.sendall(b'GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n')
s.settimeout(5)
data = b''
t = time.time()
while True:
    c = s.recv(4096)
    if not c:
        break
    data += c
sys.exit(0 if data.startswith(b'HTTP/1.1 200') and time.time() - t < 4 else 1)"
check "an idle keep-alive connection is closed after --timeout" test $? = 0
stop "$PID"

# ---- shutdown ----------------------------------------------------------------------------
start shut && P=$PORT
out=$("$PY" "$HTTP/shutdown.py" "$P" "$PID" "$tmp/example.b" /v1/msd)
wait "$PID"
rc=$?
check "SIGTERM: stops accepting, finishes the request in flight, exits 0" \
    test "$out" = "status=200 refused=1" -a "$rc" = 0
check "SIGTERM: the log says it stopped, after the request in flight was answered" \
    "$PY" -c "import json, sys
lines = open('$tmp/shut.log').read().splitlines()
stop = [i for i, l in enumerate(lines) if l == 'granmixd: stopped']
msd = [i for i, l in enumerate(lines) if l.startswith('{') and json.loads(l)['path'] == '/v1/msd'
       and json.loads(l)['status'] == 200]
sys.exit(0 if len(stop) == 1 and stop[0] == len(lines) - 1 and msd and msd[0] < stop[0] else 1)"

start shut2 --compute-seconds 1 && P=$PORT
curl -s -m 30 -o "$tmp/shut2.b" -w '%{http_code}' -H 'Content-Type: application/json' --data-binary @"$tmp/slow.json" \
    "http://127.0.0.1:$P/v1/msd" >"$tmp/shut2.code" &
helpers+=($!)
sleep 0.3
kill -INT "$PID"
wait "$PID"
rc=$?
wait "${helpers[@]}"
helpers=()
check "SIGINT during a computation: the answer is sent, exit 0" \
    test "$rc" = 0 -a -s "$tmp/shut2.b" -a "$(cat "$tmp/shut2.code")" = 503

stop "$MAIN_PID"
check "the main server exits 0 on SIGTERM" test $? = 0

# With make SAN=1 the servers run under AddressSanitizer/UBSan: any report
# (and any libmicrohttpd panic) lands in their logs.
check "no sanitizer report or library panic in any server log" \
    bash -c "! grep -l -E 'Sanitizer|runtime error:|MHD_PANIC|Fatal error' '$tmp'/*.log"

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
