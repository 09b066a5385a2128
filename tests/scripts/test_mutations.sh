#!/usr/bin/env bash
# Hundreds of mutated requests against the real granmixd (tests/http/mutate.py:
# the project's requests, mutated on their values and on their bytes, POSTed
# to every endpoint): every answer is strict JSON with the right Content-Type
# and a status of the right class (200, a 4xx problem, or a 503 budget or
# overload problem), and the server is healthy after.  GM_MUTATIONS sets the
# count (default 2000), GM_MUTATION_SEED the seed (default fixed, so a failure
# reproduces).  Ends with "N passed, M failed".
set -u
# root, GM_BIN, PY, tmp, check, the counters and the server's start and stop.
. "$(dirname "$0")/../http/harness.sh"

# A small budget keeps a mutant that asks for much work from stalling the run.
if ! start server --compute-seconds 0.5 --access-log off; then
    echo "not ok - the server did not start"
    echo "0 passed, 1 failed"
    exit 1
fi
port=$PORT
srv=$PID
n=${GM_MUTATIONS:-2000}
seed=${GM_MUTATION_SEED:-20260101}
"$PY" "$root/tests/http/mutate.py" "$port" "$n" "$seed" >"$tmp/result.json"
rc=$?
"$PY" -c "
import json, sys
d = json.load(open(sys.argv[1]))
print('# %d mutated requests (seed %d), statuses %s' % (d['requests'], d['seed'], d['statuses']))
for f in d['failures']:
    print('#   %s: %s\n#     request %s\n#     answer  %s' % (f['endpoint'], f['why'], f['request'][:160], f['answer'][:160]))
" "$tmp/result.json"
check "$n mutated requests: strict JSON, right Content-Type and status class, every one" test "$rc" = 0
check "the mutants reached validation and computation (400s, 422s and 200s among the answers)" \
    "$PY" -c "
import json, sys
s = json.load(open(sys.argv[1]))['statuses']
sys.exit(not (s.get('400', 0) > 0 and s.get('422', 0) > 0 and s.get('200', 0) > 0))" "$tmp/result.json"
code=$(curl -s -m 5 -o "$tmp/h.b" -w '%{http_code}' "http://127.0.0.1:$port/healthz")
c2=$(curl -s -m 30 -o /dev/null -w '%{http_code}' -H 'Content-Type: application/json' --data-binary @"$root/tests/cases/fig1_ternary.json" \
    "http://127.0.0.1:$port/v1/msd")
check "the server is healthy after: /healthz 200, a real request 200" test "$code" = 200 -a "$c2" = 200
stop "$srv"
rc=$?
check "and exits 0 on SIGTERM" test "$rc" = 0
check "no sanitizer report or library panic in the server log" \
    bash -c "! grep -E 'Sanitizer|runtime error:|MHD_PANIC|Fatal error' '$tmp/server.log'"
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
