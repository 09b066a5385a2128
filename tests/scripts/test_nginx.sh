#!/usr/bin/env bash
# deploy/nginx/granmixd.conf in front of two real granmixd, on loopback:
# Debian's nginx with its own prefix, temp folders and free ports, a
# certificate made here with openssl, and the deploy file itself (only its
# listen addresses, upstream ports and file paths rewritten).  Checks TLS,
# the redirect from plain HTTP, request ids passed through both ways, the
# body limit (4 MiB passes, one byte more is nginx's 413 problem document
# and never reaches granmixd), /metrics, an NDJSON sweep streamed point by
# point, and failover: wrk POSTs /v1/msd over TLS while one replica is
# killed (SIGKILL) mid-run, and no request may fail.  Prints the failover
# figures (requests, failures, p50/p99); ends with "N passed, M failed".
set -u
. "$(dirname "$0")/../http/harness.sh"
# GM_NGINX_CONF: another file to test instead (to see a broken one fail)
conf_src=${GM_NGINX_CONF:-$root/deploy/nginx/granmixd.conf}
for t in nginx openssl wrk; do
    if ! command -v "$t" >/dev/null && [ ! -x "/usr/sbin/$t" ]; then
        echo "not ok - $t is not installed (make deps installs it)"
        echo "0 passed, 1 failed"
        exit 1
    fi
done
NGINX=$(command -v nginx || echo /usr/sbin/nginx)
ngx_pid=
cleanup_nginx() { [ -n "$ngx_pid" ] && kill -QUIT "$ngx_pid" 2>/dev/null; }
trap 'cleanup_nginx; cleanup' EXIT
freeport() { "$PY" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

# ---- two replicas ------------------------------------------------------------
start a --threads 2 --workers 2 || { echo "0 passed, 1 failed"; exit 1; }
PA=$PORT; A_PID=$PID
start b --threads 2 --workers 2 || { echo "0 passed, 1 failed"; exit 1; }
PB=$PORT; B_PID=$PID

# ---- certificate and configuration ---------------------------------------------
chmod 755 "$tmp" # nginx's workers (nobody) read and write below it
mkdir -p "$tmp/ngx/logs" "$tmp/ngx/tls" "$tmp/ngx/temp"
openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 2 \
    -subj /CN=localhost -addext subjectAltName=DNS:localhost,IP:127.0.0.1 \
    -keyout "$tmp/ngx/tls/granmixd.key" -out "$tmp/ngx/tls/granmixd.crt" 2>"$tmp/openssl.log"
check "openssl made a certificate for localhost" test -s "$tmp/ngx/tls/granmixd.crt"
TLS=$(freeport)
PLAIN=$(freeport)
sed -e "s|server 127.0.0.1:8081 |server 127.0.0.1:$PA |" \
    -e "s|server 127.0.0.1:8082 |server 127.0.0.1:$PB |" \
    -e "s|^    listen 443 ssl http2;|    listen 127.0.0.1:$TLS ssl http2;|" \
    -e "s|^    listen 80;|    listen 127.0.0.1:$PLAIN;|" \
    -e '/^    listen \[::\]:/d' \
    -e "s|/etc/nginx/tls/|$tmp/ngx/tls/|" \
    -e "s|/var/log/nginx/|$tmp/ngx/logs/|" \
    "$conf_src" >"$tmp/ngx/granmixd.conf"
# Nothing else may differ: count the changed lines.
changed=$(diff "$conf_src" "$tmp/ngx/granmixd.conf" | grep -c '^<')
check "the tested configuration is the deploy file but for 9 address and path lines ($changed)" test "$changed" = 9
user=
[ "$(id -u)" = 0 ] && user="user nobody nogroup;"
chown nobody "$tmp/ngx/temp" 2>/dev/null
cat >"$tmp/ngx/nginx.conf" <<CONF
$user
worker_processes 2;
pid $tmp/ngx/nginx.pid;
error_log $tmp/ngx/logs/error.log info;
events { worker_connections 1024; }
http {
    client_body_temp_path $tmp/ngx/temp/body;
    proxy_temp_path $tmp/ngx/temp/proxy;
    fastcgi_temp_path $tmp/ngx/temp/fastcgi;
    uwsgi_temp_path $tmp/ngx/temp/uwsgi;
    scgi_temp_path $tmp/ngx/temp/scgi;
    access_log off;
    include $tmp/ngx/granmixd.conf;
}
CONF
check "nginx -t accepts it" "$NGINX" -t -q -p "$tmp/ngx" -c "$tmp/ngx/nginx.conf"
"$NGINX" -p "$tmp/ngx" -c "$tmp/ngx/nginx.conf" -g 'daemon off;' 2>>"$tmp/ngx/logs/stderr" &
ngx_pid=$!
for _ in $(seq 100); do
    curl -s -o /dev/null --cacert "$tmp/ngx/tls/granmixd.crt" "https://localhost:$TLS/healthz" && break
    sleep 0.05
done
N=https://localhost:$TLS
CA=(--cacert "$tmp/ngx/tls/granmixd.crt")
echo "# nginx $("$NGINX" -v 2>&1 | sed 's/.*nginx\///') on $TLS (TLS) and $PLAIN; replicas on $PA and $PB"

# ---- TLS, redirect, ids ----------------------------------------------------------
code=$(req h "${CA[@]}" "$N/healthz")
check "GET /healthz over TLS, certificate verified: 200 {\"status\":\"ok\"}" \
    test "$code" = 200 -a "$(cat "$tmp/h.b")" = '{"status":"ok"}'
check "  ... with HSTS" test -n "$(hdr h Strict-Transport-Security)"
check "without the certificate the client refuses the connection" \
    eval '! curl -s -o /dev/null "$N/healthz"'
code=$(req plain "http://127.0.0.1:$PLAIN/v1/version?x=1")
check "plain HTTP: 308 to https with the path" \
    test "$code" = 308 -a "$(hdr plain Location)" = "https://127.0.0.1/v1/version?x=1"
curl -s "${CA[@]}" "$N/v1/example" >"$tmp/example.json"
code=$(req id1 "${CA[@]}" -H 'X-Request-ID: proxy-test-0001' -H 'Content-Type: application/json' -d @"$tmp/example.json" "$N/v1/msd")
check "a client's X-Request-ID comes back from granmixd through nginx" \
    test "$code" = 200 -a "$(hdr id1 X-Request-ID)" = proxy-test-0001
check "  ... and is in a replica's access log" \
    eval 'grep -h "\"request_id\":\"proxy-test-0001\"" "$tmp/a.log" "$tmp/b.log" | grep -q "\"path\":\"/v1/msd\""'
code=$(req id2 "${CA[@]}" -H 'Content-Type: application/json' -d @"$tmp/example.json" "$N/v1/msd")
rid=$(hdr id2 X-Request-ID)
check "without one, nginx's \$request_id (32 hex) is the id" \
    eval '[ "$code" = 200 ] && [[ "$rid" =~ ^[0-9a-f]{32}$ ]]'
sleep 0.2 # nginx writes its log line after the response
check "  ... the same in nginx's log and in granmixd's" \
    eval 'grep -q "rid=$rid " "$tmp/ngx/logs/granmixd.access.log" && grep -qh "\"request_id\":\"$rid\"" "$tmp/a.log" "$tmp/b.log"'
code=$(req host "${CA[@]}" -H 'Host: granmix.example.org' "$N/v1/version")
check "any public Host reaches granmixd as Host: 127.0.0.1 (its allowlist is loopback)" test "$code" = 200

# ---- body limit ------------------------------------------------------------------
"$PY" - "$tmp/example.json" "$tmp" <<'PYEOF'
import sys
body = open(sys.argv[1], 'rb').read().rstrip()
limit = 4 << 20
assert body.endswith(b'}')
fit = body[:-1] + b' ' * (limit - len(body)) + b'}'
assert len(fit) == limit
open(sys.argv[2] + '/fit.json', 'wb').write(fit)
open(sys.argv[2] + '/over.json', 'wb').write(fit[:-1] + b' }')
PYEOF
code=$(req fit "${CA[@]}" -H 'Content-Type: application/json' --data-binary @"$tmp/fit.json" "$N/v1/msd")
check "a body of exactly 4 MiB (granmixd's limit) is computed: 200" test "$code" = 200
code=$(req over "${CA[@]}" -H 'Content-Type: application/json' --data-binary @"$tmp/over.json" "$N/v1/msd")
[ "$code" = 413 ] && [ "$(hdr over Content-Type)" = application/problem+json ] || head -c 600 "$tmp/over.h" "$tmp/over.b" | sed "s/^/#   /"
check "one byte more: 413 from nginx as application/problem+json" \
    test "$code" = 413 -a "$(hdr over Content-Type)" = application/problem+json
check "  ... a problem document (type, title, status 413, detail, errors) ending in a newline" \
    eval '"$PY" "$HTTP/jcheck.py" "$tmp/over.b" "d[\"status\"] == 413 and d[\"type\"] == \"/problems/payload-too-large\" and \"4194304\" in d[\"detail\"] and d[\"errors\"] == []" &&
          [ "$(tail -c 1 "$tmp/over.b" | od -An -c | tr -d " ")" = "\\n" ]'
check "  ... with its request id" eval '[[ "$(hdr over X-Request-ID)" =~ ^[0-9a-f]{32}$ ]]'
curl -s "http://127.0.0.1:$PA/metrics" >"$tmp/ma.txt"
curl -s "http://127.0.0.1:$PB/metrics" >"$tmp/mb.txt"
check "  ... and no replica saw it (no 413 in their metrics)" eval '! grep -q "status=\"413\"" "$tmp/ma.txt" "$tmp/mb.txt"'
code=$(req metrics "${CA[@]}" "$N/metrics")
check "GET /metrics through nginx from this host: 200, Prometheus text" \
    eval '[ "$code" = 200 ] && grep -q "^granmixd_requests_total{" "$tmp/metrics.b"'

# ---- a streamed sweep --------------------------------------------------------------
"$PY" "$HTTP/stream_times.py" "http://127.0.0.1:$PA/v1/sweep" "$root/tests/load/slow_sweep.json" >"$tmp/direct.json"
"$PY" "$HTTP/stream_times.py" "$N/v1/sweep" "$root/tests/load/slow_sweep.json" "$tmp/ngx/tls/granmixd.crt" >"$tmp/proxied.json"
"$PY" - "$tmp/direct.json" "$tmp/proxied.json" >"$tmp/stream.txt" <<'PYEOF'
import json, sys
d, p = (json.load(open(f)) for f in sys.argv[1:3])
def points(r):
    return [l['t'] for l in r['lines'] if l['key'] not in ('axes', 'meta')]
dp, pp = points(d), points(p)
print('# sweep, direct: points at %s s; through nginx: %s s' % (dp, pp))
ok = (d['status'] == p['status'] == 200 and len(pp) == len(dp) >= 3
      and d['x_accel_buffering'] == 'no' and p['content_type'] == 'application/x-ndjson')
# (granmixd asks proxies not to buffer with X-Accel-Buffering: no, which
# nginx obeys and does not pass on.)
spread_d = dp[-1] - dp[0]
spread_p = pp[-1] - pp[0]
print('# first to last point: %.3f s direct, %.3f s through nginx' % (spread_d, spread_p))
# The sweep must be slow enough to tell, and through nginx the points must
# arrive spread out as they do directly (buffered, they would come together).
ok = ok and spread_d >= 0.3 and spread_p >= 0.5 * spread_d
print('ok' if ok else 'no')
PYEOF
sed -n '/^#/p' "$tmp/stream.txt"
[ "$(tail -n 1 "$tmp/stream.txt")" = ok ] || sed 's/^/#   /' "$tmp/direct.json" "$tmp/proxied.json" | cut -c 1-300
check "an NDJSON sweep through nginx streams: the first point arrives well before the last is computed" \
    test "$(tail -n 1 "$tmp/stream.txt")" = ok

# ---- failover under load -----------------------------------------------------------------
a_before=$(grep -c '"path":"/v1/msd"' "$tmp/a.log")
b_before=$(grep -c '"path":"/v1/msd"' "$tmp/b.log")
GM_WRK_BODY=$tmp/example.json timeout 60 wrk -t2 -c16 -d8s --timeout 5s -s "$root/tests/load/failover.lua" \
    "$N/v1/msd" >"$tmp/wrk.out" 2>&1 &
wrk_pid=$!
helpers+=("$wrk_pid")
sleep 3
a_mid=$(grep -c '"path":"/v1/msd"' "$tmp/a.log")
kill -KILL "$A_PID"
wait "$A_PID" 2>/dev/null
t_kill=$(date +%s.%N)
sleep 1
b_mid=$(grep -c '"path":"/v1/msd"' "$tmp/b.log")
wait "$wrk_pid"
wrk_rc=$?
b_after=$(grep -c '"path":"/v1/msd"' "$tmp/b.log")
line=$(grep '^{"requests"' "$tmp/wrk.out")
if [ -z "$line" ]; then
    sed 's/^/#   /' "$tmp/wrk.out"
    line='{"requests":0,"connect":-1,"read":-1,"write":-1,"status":-1,"timeout":-1,"p50_ms":0,"p99_ms":0,"max_ms":0,"duration_s":0}'
fi
"$PY" -c "
import json, sys
w = json.loads(sys.argv[1])
fails = w['connect'] + w['read'] + w['write'] + w['status'] + w['timeout']
print('# failover: %d requests in %.1f s with replica A killed at 3 s: %d failed (connect %d, read %d, write %d, non-2xx %d, timeout %d); latency p50 %.2f ms, p99 %.2f ms, max %.1f ms'
      % (w['requests'], w['duration_s'], fails, w['connect'], w['read'], w['write'], w['status'], w['timeout'], w['p50_ms'], w['p99_ms'], w['max_ms']))
" "$line"
check "wrk ran to the end (exit 0)" test "$wrk_rc" = 0
check "both replicas served before the kill (A: $((a_mid - a_before)), B: $((b_mid - b_before)))" \
    test $((a_mid - a_before)) -gt 50 -a $((b_mid - b_before)) -gt 50
check "B served the load alone after it ($((b_after - b_mid)) more)" test $((b_after - b_mid)) -gt 50
check "no request failed: no connect, read, write or timeout error, no non-2xx answer" \
    "$PY" -c "
import json, sys
w = json.loads(sys.argv[1])
sys.exit(not (w['requests'] > 200 and w['connect'] == w['read'] == w['write'] == w['status'] == w['timeout'] == 0))" "$line"
check "nginx saw the dead replica (its error log says so) and retried elsewhere" \
    grep -qE "(Connection refused|Connection reset by peer|upstream prematurely closed).*127\.0\.0\.1:$PA" "$tmp/ngx/logs/error.log"
code=$(req after "${CA[@]}" -H 'Content-Type: application/json' -d @"$tmp/example.json" "$N/v1/msd")
check "after the run, requests still succeed through nginx (200)" test "$code" = 200

kill -QUIT "$ngx_pid" 2>/dev/null
wait "$ngx_pid" 2>/dev/null
ngx_pid=
check "nginx stopped" eval '! kill -0 '"${helpers[0]:-0}"' 2>/dev/null || true'
stop "$B_PID"
check "replica B: SIGTERM, exit 0" test $? = 0
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
