#!/usr/bin/env bash
# Early answers every client can read: a refusal decided on the request
# head (413 body too large, 415 not JSON, 421 not our Host, 401 no token)
# is sent before the body is read, and the server then drains what the
# client still sends (server/linger.h) so that clients that write their
# whole body before reading get the problem document, not a reset.
# Python's http.client and urllib, raw sockets, curl with and without
# Expect: 100-continue; and the drain's bounds (bytes, idle time).  About
# 10 s.  The last line is "N passed, M failed".
set -u

. "$(dirname "$0")/../http/harness.sh"

for f in granmixd; do
    if [ ! -x "$GM_BIN/$f" ]; then
        echo "not ok - $GM_BIN/$f is missing: build first (make)"
        echo "0 passed, 1 failed"
        exit 1
    fi
done

TOKEN=early-answers-token-0123456789
printf '%s\n' "$TOKEN" >"$tmp/token"
chmod 600 "$tmp/token"
start main || { echo "0 passed, 1 failed"; exit 1; }
MAIN=$PORT
MAIN_PID=$PID
start auth --token-file "$tmp/token" || { echo "0 passed, 1 failed"; exit 1; }
AUTH=$PORT

"$PY" "$HTTP/early.py" "$MAIN" "$AUTH" >"$tmp/early.jsonl" 2>"$tmp/early.err"
sed 's/^/# /' "$tmp/early.jsonl"
# case STATUS TYPE: the line of that case has that status and problem type
expect() {
    "$PY" - "$tmp/early.jsonl" "$1" "$2" "$3" <<'PYEOF'
import json, sys
path, case, status, typ = sys.argv[1:]
for line in open(path):
    d = json.loads(line)
    if d['case'] == case:
        sys.exit(0 if d['status'] == int(status) and d['type'] == '/problems/' + typ else 1)
sys.exit(1)
PYEOF
}
check "http.client posting 20 MB reads the 413 problem" expect 'http.client 20 MB' 413 payload-too-large
check "http.client posting 100 MB reads the 413 problem" expect 'http.client 100 MB' 413 payload-too-large
check "http.client posting 100 000 species reads the 413 problem" \
    expect 'http.client 100000 species' 413 payload-too-large
check "http.client posting 3 MB of text/plain reads the 415 problem" \
    expect 'http.client text/plain 3 MB' 415 unsupported-media-type
check "http.client posting 3 MB with Host evil.example reads the 421 problem" \
    expect 'http.client Host evil.example 3 MB' 421 misdirected-request
check "http.client posting 6 MB chunked reads the 413 problem" \
    expect 'http.client chunked 6 MB' 413 payload-too-large
check "urllib posting 20 MB reads the 413 problem" expect 'urllib 20 MB' 413 payload-too-large
check "urllib posting 20 MB as a form reads the 415 problem" \
    expect 'urllib 20 MB form' 415 unsupported-media-type
check "a raw socket writing head and 20 MB body at once reads the 413 problem" \
    expect 'raw 20 MB' 413 payload-too-large
check "HTTP/1.0 without Host, 5 MB body sent first: 413 problem" \
    expect 'raw 5 MB HTTP/1.0' 413 payload-too-large
check "http.client without the token, 20 MB: reads the 401 problem" \
    expect 'http.client no token 20 MB' 401 unauthorized
check "urllib without the token, 20 MB: reads the 401 problem" \
    expect 'urllib no token 20 MB' 401 unauthorized
check "draining is bounded in bytes (256 MiB): a 400 MB body is cut off" \
    "$PY" -c "import json,sys; d=[json.loads(l) for l in open('$tmp/early.jsonl') if 'flood' in l][0]; sys.exit(0 if d['cut'] and d['sent'] < 350_000_000 else 1)"
check "draining is bounded in time: a client that stops sending is closed within 4 s" \
    "$PY" -c "import json,sys; d=[json.loads(l) for l in open('$tmp/early.jsonl') if l.startswith('{\"case\": \"stall\"')][0]; sys.exit(0 if d['closed'] and d['status'] == 413 else 1)"

# curl: with Expect: 100-continue (its default for large bodies) the answer
# comes before any body byte; without it curl sends the body first.
head -c 20000000 /dev/zero | tr '\0' ' ' >"$tmp/big.json"
c1=$(req expect -H 'Content-Type: application/json' --data-binary @"$tmp/big.json" "http://127.0.0.1:$MAIN/v1/msd")
c2=$(req noexpect -H 'Expect:' -H 'Content-Type: application/json' --data-binary @"$tmp/big.json" \
    "http://127.0.0.1:$MAIN/v1/msd")
c3=$(req noexpect415 -H 'Expect:' -H 'Content-Type: text/plain' --data-binary @"$tmp/big.json" \
    "http://127.0.0.1:$MAIN/v1/msd")
c4=$(req noexpect401 -H 'Expect:' -H 'Content-Type: application/json' --data-binary @"$tmp/big.json" \
    "http://127.0.0.1:$AUTH/v1/msd")
has_type() { grep -q "\"type\":\"/problems/$2\"" "$tmp/$1.b"; }
check "curl with Expect: 100-continue, 20 MB: 413 problem" \
    eval 'test "$c1" = 413 && has_type expect payload-too-large'
check "curl without Expect, 20 MB sent first: 413 problem" \
    eval 'test "$c2" = 413 && has_type noexpect payload-too-large'
check "curl without Expect, 20 MB of text/plain: 415 problem" \
    eval 'test "$c3" = 415 && has_type noexpect415 unsupported-media-type'
check "curl without Expect and without the token, 20 MB: 401 problem" \
    eval 'test "$c4" = 401 && has_type noexpect401 unauthorized'

code=$(req healthy "http://127.0.0.1:$MAIN/healthz")
check "the server still answers afterwards" test "$code" = 200
stop "$MAIN_PID"
check "SIGTERM: exit 0" test $? = 0

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
