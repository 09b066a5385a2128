#!/usr/bin/env bash
# Sweeps across ill-conditioned HCS problems (eps = 1, beta from -0.9 to
# -1 + 1e-10; eps = 0.999999 near beta = -1): every point is answered, with
# continuation on and off, and gives the same numbers and error estimate as
# the single request (the solution does not depend on the starting guess).
# Env: GM_BIN = folder holding granmix (default: bin/ of this tree).
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
GM_BIN=${GM_BIN:-$root/bin}
py=/usr/bin/python3
[ -x "$py" ] || py=python3
"$py" - "$GM_BIN/granmix" <<'PY'
import json, subprocess, sys
exe = sys.argv[1]
b2 = [{"mass": 1, "diameter": 1, "density": 0.01},
      {"mass": 10, "diameter": 2, "density": 0.005, "inertia": 0.3}]
grids = {1: [-0.9, -0.99, -0.999, -0.9999, -0.99999, -0.999999, -0.9999999, -0.99999999,
             -0.999999999, -0.9999999999],
         0.999999: [-0.999999, -0.9999999, -0.99999999, -0.999999999, -0.9999999999]}
passed = failed = 0

def check(ok, what):
    global passed, failed
    if ok:
        passed += 1
    else:
        failed += 1
        print("FAIL " + what)

def run(args, body):
    p = subprocess.run([exe] + args, input=json.dumps(body), capture_output=True, text=True,
                       timeout=120)
    return p.returncode, p.stdout

for eps, betas in grids.items():
    single = {}
    for beta in betas:
        rc, out = run(["temperatures", "-"],
                      {"species": b2, "restitution": {"normal": eps, "tangential": beta}})
        check(rc == 0, "eps=%g beta=%r single request: %s" % (eps, beta, out[:200]))
        single[beta] = json.loads(out) if rc == 0 else None
    for cont in (True, False):
        sweep = {"endpoint": "temperatures", "continuation": cont,
                 "base": {"species": b2, "restitution": {"normal": eps, "tangential": -0.5}},
                 "axes": [{"path": "/restitution/tangential", "values": betas}]}
        rc, out = run(["--ndjson", "sweep", "-"], sweep)
        points = [json.loads(l) for l in out.splitlines() if l.strip()]
        answered = {p["values"][0]: p["response"] for p in points if "response" in p}
        check(len(answered) == len(betas),
              "eps=%g continuation=%s: %d of %d points answered"
              % (eps, cont, len(answered), len(betas)))
        for beta in betas:
            r, s = answered.get(beta), single.get(beta)
            if r is None or s is None:
                continue
            check(r["species"] == s["species"] and
                  r["meta"]["error_estimate"] == s["meta"]["error_estimate"],
                  "eps=%g beta=%r continuation=%s: the sweep point differs from the single "
                  "request (T_rot %r vs %r, estimate %r vs %r)"
                  % (eps, beta, cont, r["species"][0]["T_rot"], s["species"][0]["T_rot"],
                     r["meta"]["error_estimate"], s["meta"]["error_estimate"]))
print("%d passed, %d failed" % (passed, failed))
sys.exit(1 if failed else 0)
PY
