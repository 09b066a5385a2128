#!/usr/bin/env bash
# Sweeps through the CLI and a live granmixd, and the dashboard's files:
#   - the held-back Fig. 2- and Fig. 4-like grids (and a heavy tracer) against
#     independent mpmath references to 1e-8, with and without continuation;
#   - beta from 0.9 down to -0.9999: every point converged;
#   - POST /v1/sweep gives the CLI's bytes as JSON, CSV and NDJSON; NDJSON is
#     streamed (the first point arrives long before the last); a client that
#     goes away frees its compute thread; the budget gives 503 points;
#     refusals and Accept;
#   - GET / and /web/*: content types, HEAD, 405, and nothing else reachable
#     (path traversal, encoded or not).
# Prints "ok - ..." / "not ok - ..." per check and "N passed, M failed".
set -u

. "$(dirname "$0")/../http/harness.sh"

js() { "$PY" "$HTTP/jcheck.py" "$1" "$2"; }

# ---- references ---------------------------------------------------------------

while IFS= read -r line; do
    case $line in
    "ok - "*) ok "${line#ok - }" ;;
    *) not_ok "${line#not ok - }" ;;
    esac
done < <("$PY" "$root/tests/sweep/check.py" "$GM_BIN/granmix" 2>&1)

cat >"$tmp/beta.json" <<'EOF'
{"endpoint": "diffusion",
 "base": {"species": [
    {"name": "m1", "mass": 1, "diameter": 1, "density": 0.001},
    {"name": "m100", "mass": 100, "diameter": 4.641588833612779, "density": 0.001},
    {"name": "m500", "mass": 500, "diameter": 7.937005259840998, "density": 0.001}],
  "restitution": {"normal": 0.5, "tangential": 0.5}},
 "axes": [{"path": "/restitution/tangential", "from": 0.9, "to": -0.9999, "points": 400}]}
EOF
"$GM_BIN/granmix" sweep "$tmp/beta.json" >"$tmp/beta.out"
check "beta from 0.9 down to -0.9999 (400 points): every point converged" \
    js "$tmp/beta.out" "d['meta']['succeeded'] == 400 and all('response' in p for p in d['points'])
        and d['points'][-1]['values'] == [-0.9999]
        and all(p['response']['meta']['hcs']['residual'] < 1e-12 for p in d['points'])"

# ---- the server --------------------------------------------------------------

start main || exit 1
U="http://127.0.0.1:$PORT"

"$PY" - "$root/tests/sweep/cases.json" "$tmp/fig4.json" <<'EOF'
import json, sys
json.dump(json.load(open(sys.argv[1]))["fig4_holdback"]["sweep"], open(sys.argv[2], "w"))
EOF
parity=1
for fmt in json csv ndjson; do
    case $fmt in
    json) accept=application/json flag= ;;
    csv) accept=text/csv flag=--csv ;;
    ndjson) accept=application/x-ndjson flag=--ndjson ;;
    esac
    for f in "$tmp/fig4.json" "$tmp/beta.json"; do
        code=$(req par -H "Accept: $accept" -H 'Content-Type: application/json' --data-binary @"$f" "$U/v1/sweep")
        "$GM_BIN/granmix" $flag sweep "$f" >"$tmp/par.cli"
        if [ "$code" != 200 ] || ! cmp -s "$tmp/par.cli" "$tmp/par.b"; then
            parity=0
            echo "#   differs: $fmt $(basename "$f") (status $code)"
        fi
        case $(hdr par Content-Type) in
        "$accept"*) ;;
        *) parity=0; echo "#   $fmt: Content-Type $(hdr par Content-Type)" ;;
        esac
    done
done
check "POST /v1/sweep gives the CLI's bytes as JSON, CSV and NDJSON, with their types" \
    test $parity = 1
check "NDJSON is chunked" test "$(hdr par Transfer-Encoding)" = chunked

# A slow sweep (ODE path at every point): lines arrive as they are computed.
cat >"$tmp/slow.json" <<'EOF'
{"endpoint": "msd",
 "base": {"species": [
    {"name": "a", "mass": 1, "diameter": 1, "density": 0.01, "T_tr": 1, "T_rot": 0.2},
    {"name": "b", "mass": 5, "diameter": 1.5, "density": 0.01, "T_tr": 3, "T_rot": 1}],
  "restitution": {"normal": 0.7, "tangential": 0.5}, "start": "given",
  "times": {"from": 0.01, "to": 1e5, "points": 30}, "tolerance": 1e-12},
 "axes": [{"path": "/restitution/normal", "from": 0.3, "to": 0.95, "points": 40}]}
EOF
curl -s -N -m 60 -H 'Accept: application/x-ndjson' -H 'Content-Type: application/json' --data-binary @"$tmp/slow.json" "$U/v1/sweep" |
    "$PY" -c '
import sys, time, json
t0 = time.monotonic(); stamps = []; lines = []
for line in sys.stdin:
    stamps.append(time.monotonic() - t0); lines.append(json.loads(line))
ok = (len(lines) == 42 and "axes" in lines[0] and "meta" in lines[-1]
      and lines[-1]["meta"]["succeeded"] == 40 and stamps[1] < 0.5 * stamps[-1])
print("first point after %.3f s, last after %.3f s" % (stamps[1], stamps[-1]), file=sys.stderr)
sys.exit(0 if ok else 1)' 2>"$tmp/stream.txt"
check "NDJSON streams: the first point arrives long before the last ($(cat "$tmp/stream.txt"))" \
    test "${PIPESTATUS[1]}" = 0

"$PY" - "$tmp/slow.json" "$tmp/slower.json" <<'EOF'
import json, sys
sw = json.load(open(sys.argv[1])); sw["axes"][0]["points"] = 2000
json.dump(sw, open(sys.argv[2], "w"))
EOF
start one --workers 1 || exit 1
P1=$PORT
timeout 0.5 curl -s -N -H 'Accept: application/x-ndjson' -H 'Content-Type: application/json' --data-binary @"$tmp/slower.json" \
    "http://127.0.0.1:$P1/v1/sweep" >/dev/null
t0=$(date +%s%N)
code=$(curl -s -m 10 -o /dev/null -w '%{http_code}' -H 'Content-Type: application/json' --data-binary @"$tmp/fig4.json" \
    "http://127.0.0.1:$P1/v1/sweep")
ms=$((($(date +%s%N) - t0) / 1000000))
check "a client that leaves a streamed sweep frees the compute thread (next sweep: $code in $ms ms)" \
    test "$code" = 200 -a "$ms" -lt 3000

start budget --compute-seconds 0.3 || exit 1
code=$(req budget -H 'Content-Type: application/json' --data-binary @"$tmp/slower.json" "http://127.0.0.1:$PORT/v1/sweep")
check "past the compute budget the sweep is 200 and the remaining points are 503 documents" \
    js "$tmp/budget.b" "d['meta']['points'] == 2000 and 0 < d['meta']['succeeded'] < 2000
        and d['points'][-1]['error']['status'] == 503
        and d['points'][-1]['error']['type'] == '/problems/budget-exceeded'
        and 'budget' in d['meta']['warnings'][0]"

code=$(req bad -H 'Content-Type: application/json' --data-binary '{"endpoint":"msd","base":{},"axes":[{"path":"/x","values":[1]}]}' \
    "$U/v1/sweep")
check "a sweep whose axis names nothing: 422 at /axes/0/path" \
    test "$code" = 422 -a "$(hdr bad Content-Type)" = application/problem+json
check "  ... the problem names the pointer" \
    js "$tmp/bad.b" "d['errors'][0]['pointer'] == '/axes/0/path'"
code=$(req bad2 -H 'Accept: application/x-ndjson' -H 'Content-Type: application/json' --data-binary '[]' "$U/v1/sweep")
check "an NDJSON sweep refused as a whole is a problem document (400)" \
    test "$code" = 400 -a "$(hdr bad2 Content-Type)" = application/problem+json
code=$(req acc -H 'Accept: text/html' -H 'Content-Type: application/json' --data-binary @"$tmp/fig4.json" "$U/v1/sweep")
check "406 for a sweep in a type it does not have" test "$code" = 406
code=$(req acc2 -H 'Accept: application/x-ndjson' -H 'Content-Type: application/json' --data-binary '{}' "$U/v1/msd")
check "NDJSON is for sweeps only (406 on /v1/msd)" test "$code" = 406
code=$(req get -X GET "$U/v1/sweep")
check "GET /v1/sweep: 405 with Allow" test "$code" = 405 -a "$(hdr get Allow)" = "POST, OPTIONS"

# ---- the dashboard's files -----------------------------------------------------

code=$(req root "$U/")
check "GET / is the dashboard (text/html, CSP)" \
    test "$code" = 200 -a "$(hdr root Content-Type)" = "text/html; charset=utf-8" \
    -a -n "$(hdr root Content-Security-Policy)"
check "  ... which loads only files the server has" \
    bash -c "grep -o '\(src\|href\)=\"/[^\"]*' '$tmp/root.b' | sed 's/.*=\"//' |
        grep -v '^/openapi.json$\|^/v1/version$' | while read -r p; do
        c=\$(curl -s -o /dev/null -w '%{http_code}' '$U'\$p); [ \"\$c\" = 200 ] || exit 1; done"
types=1
for p in /web/app.js:text/javascript /web/style.css:text/css \
    /web/vendor/uPlot.iife.min.js:text/javascript /web/vendor/uPlot.min.css:text/css \
    /web/vendor/uPlot.LICENSE.txt:text/plain; do
    code=$(req asset "$U${p%%:*}")
    case "$code $(hdr asset Content-Type)" in
    "200 ${p#*:}; charset=utf-8") ;;
    *) types=0; echo "#   ${p%%:*}: $code $(hdr asset Content-Type)" ;;
    esac
    cmp -s "$tmp/asset.b" "$root${p%%:*}" || { types=0; echo "#   ${p%%:*}: not the file"; }
done
check "the dashboard's files with their content types, byte for byte" test $types = 1
code=$(curl -s -I -o "$tmp/head.h" -w '%{http_code}' "$U/")
check "HEAD / is 200 with the page's length" \
    test "$code" = 200 -a "$(tr -d '\r' <"$tmp/head.h" | sed -n 's/^Content-Length: //Ip')" \
    = "$(wc -c <"$root/web/index.html" | tr -d ' ')"
code=$(req post -H 'Content-Type: application/json' --data-binary x "$U/")
check "POST / is 405" test "$code" = 405
trav=1
for p in /web/../Makefile /web/%2e%2e/Makefile /web/..%2fMakefile /web/vendor/../../Makefile \
    /..%2f..%2fetc/passwd //etc/passwd /web/ /web /index.html /web/assets.h /web/embed.c \
    /web/app.js/ /WEB/app.js /web//app.js /web/app.js%2f; do
    code=$(curl -s --path-as-is -o /dev/null -w '%{http_code}' "$U$p")
    [ "$code" = 404 ] || { trav=0; echo "#   $p: $code"; }
done
check "no other path reaches a file (traversal, encodings, sources): all 404" test $trav = 1
code=$(req query "$U/web/app.js?v=1")
check "a query string does not change the file" test "$code" = 200

for p in "${servers[@]}"; do kill -TERM "$p" 2>/dev/null; done
wait 2>/dev/null
servers=()
if grep -l "ERROR: AddressSanitizer\|runtime error:\|LeakSanitizer" "$tmp"/*.log >/dev/null 2>&1; then
    not_ok "no sanitizer report in any server log"
else
    ok "no sanitizer report in any server log"
fi

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
