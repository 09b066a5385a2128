#!/usr/bin/env bash
# granmix simulate and POST /v1/simulate: the theory part is the msd
# response byte for byte, the simulation's series have the documented shape,
# the same seed gives the same bytes, an elastic gas keeps its energy, the
# request errors point at their fields, and the server refuses work past its
# budget.  Small runs only (a few seconds in all).
# Ends with "N passed, M failed"; exits non-zero on any failure.
set -u

# The server's start and stop, tmp, ok / not_ok and the counters.
. "$(dirname "$0")/../http/harness.sh"
bin=$GM_BIN
py=$PY

# pycheck NAME CODE: runs python CODE (with json, sys, and tmp = the folder).
pycheck() {
    local name=$1 code=$2
    if "$py" -c "import json, sys
tmp = sys.argv[1]
$code" "$tmp" 2>"$tmp/pyerr"; then
        ok "$name"
    else
        not_ok "$name" "$(tail -n 3 "$tmp/pyerr")"
    fi
}

# A binary rough mixture, a smooth-and-q=0 mixture, and an elastic one.
base='"species": [{"name": "light", "mass": 1, "diameter": 1, "density": 0.01},
                  {"name": "heavy", "mass": 4, "diameter": 1.5, "density": 0.005}],
      "restitution": {"normal": 0.8, "tangential": 0.4},
      "times": [0, 5, 50, 20, 200]'
echo "{$base}" >"$tmp/msd.json"
echo "{$base, \"simulation\": {\"particles\": 3000, \"replicas\": 3, \"seed\": 11}}" >"$tmp/sim.json"
echo "{$base, \"simulation\": {\"particles\": 3000, \"replicas\": 3, \"seed\": 12}}" >"$tmp/sim12.json"

# 1. the response: theory byte for byte, then the simulation
"$bin/granmix" msd "$tmp/msd.json" >"$tmp/msd.out"
if "$bin/granmix" simulate "$tmp/sim.json" >"$tmp/sim.out" 2>"$tmp/sim.err"; then
    ok "simulate exits 0"
else
    not_ok "simulate exits 0" "$(head -c 300 "$tmp/sim.out" "$tmp/sim.err")"
fi
pycheck "the theory is the msd response byte for byte" '
sim = open(tmp + "/sim.out").read().rstrip("\n")
msd = open(tmp + "/msd.out").read().rstrip("\n")
at = sim.rindex(",\"simulation\":")
assert sim[:at] + "}" == msd, "theory differs"
'
pycheck "simulation: every series at every time, T_rot and errors where they exist" '
d = json.load(open(tmp + "/sim.out"))
s = d["simulation"]
nt = len(d["times"])
assert s["particles"] == 3000 and s["replicas"] == 3 and s["seed"] == 11
assert s["collisions"] > 1000 and s["candidates"] >= s["collisions"]
assert [x["particles"] for x in s["species"]] == [2000, 1000]
for k, sp in enumerate(s["species"]):
    assert sp["name"] == d["species"][k]["name"]
    for key in ("T_tr_series", "T_tr_series_err", "T_rot_series", "T_rot_series_err",
                "msd", "msd_err", "vacf", "vacf_err"):
        assert len(sp[key]) == nt, key
        assert all(isinstance(v, float) or isinstance(v, int) for v in sp[key]), key
    # t = 0: the theory'"'"'s temperatures exactly, no displacement
    assert abs(sp["T_tr_series"][0] / d["species"][k]["T_tr"] - 1) < 1e-12
    assert abs(sp["T_rot_series"][0] / d["species"][k]["T_rot"] - 1) < 1e-12
    assert sp["msd"][0] == 0
    assert all(e > 0 for e in sp["msd_err"][1:])
    # the order of the times is the request'"'"'s: 5 < 20 < 50 < 200
    m = sp["msd"]
    assert m[1] < m[3] < m[2] < m[4]
'
pycheck "simulated and theoretical temperatures and MSD agree to about 10 %" '
d = json.load(open(tmp + "/sim.out"))
for k, sp in enumerate(d["simulation"]["species"]):
    th = d["species"][k]
    for j in range(1, len(d["times"])):
        Tth = th["T_tr"] * (1 + d["times"][j] / d["tau0"]) ** -2
        assert abs(sp["T_tr_series"][j] / Tth - 1) < 0.1, (k, j)
        assert abs(sp["msd"][j] / th["msd"][j] - 1) < 0.1, (k, j)
'

# 2. same seed, same bytes; another seed differs.
"$bin/granmix" simulate "$tmp/sim.json" >"$tmp/sim2.out" 2>/dev/null
"$bin/granmix" simulate "$tmp/sim12.json" >"$tmp/sim12.out" 2>/dev/null
if cmp -s "$tmp/sim.out" "$tmp/sim2.out"; then ok "same seed, same bytes"; else not_ok "same seed, same bytes"; fi
# on 1 and on 2 threads: section 6, through the server (its compute budget
# makes a run too large refused, with the thread count in the message).
pycheck "another seed, another simulation, the same theory" '
a = open(tmp + "/sim.out").read(); b = open(tmp + "/sim12.out").read()
i, j = a.rindex(",\"simulation\":"), b.rindex(",\"simulation\":")
assert a[:i] == b[:j] and a[i:] != b[j:]
'

# 3. an elastic, perfectly rough gas keeps its energy to round-off; one
#    replica has no error bars; a smooth gas has no T_rot
cat >"$tmp/elastic.json" <<'EOF'
{"species": [{"mass": 1, "diameter": 1, "density": 0.01}],
 "restitution": {"normal": 1, "tangential": 1},
 "times": [0, 50, 100, 200, 400],
 "simulation": {"particles": 2000, "replicas": 1, "seed": 3}}
EOF
"$bin/granmix" simulate "$tmp/elastic.json" >"$tmp/elastic.out" 2>/dev/null
pycheck "elastic rough gas: T_tr + T_rot conserved to 1e-12; no error bars with one replica" '
d = json.load(open(tmp + "/elastic.out"))
sp = d["simulation"]["species"][0]
E = [a + b for a, b in zip(sp["T_tr_series"], sp["T_rot_series"])]
assert max(abs(e / E[0] - 1) for e in E) < 1e-12, E
assert d["simulation"]["collisions"] > 10000
assert all(v is None for v in sp["T_tr_series_err"] + sp["msd_err"])
assert any("one replica" in w for w in d["simulation"]["warnings"])
'
cat >"$tmp/smooth.json" <<'EOF'
{"species": [{"mass": 1, "diameter": 1, "density": 0.01},
             {"mass": 2, "diameter": 1, "density": 0.01, "inertia": 0}],
 "restitution": {"normal": 0.9, "tangential": -1},
 "times": [0, 30], "simulation": {"particles": 1000, "replicas": 2}}
EOF
"$bin/granmix" simulate "$tmp/smooth.json" >"$tmp/smooth.out" 2>/dev/null
pycheck "smooth particles: T_rot series are null" '
d = json.load(open(tmp + "/smooth.out"))
for sp in d["simulation"]["species"]:
    assert sp["T_rot_series"] is None and sp["T_rot_series_err"] is None
assert d["simulation"]["seed"] == 1
'

# 4. a tracer is a test particle species, said so in the warnings
cat >"$tmp/tracer.json" <<'EOF'
{"species": [{"name": "gas", "mass": 1, "diameter": 1, "density": 0.01},
             {"name": "tracer", "mass": 10, "diameter": 2, "density": 0}],
 "restitution": {"normal": 0.9, "tangential": 0.5},
 "times": [0, 20, 100], "simulation": {"particles": 2000, "replicas": 2, "seed": 5}}
EOF
"$bin/granmix" simulate "$tmp/tracer.json" >"$tmp/tracer.out" 2>/dev/null
pycheck "tracers: simulated as test particles" '
d = json.load(open(tmp + "/tracer.out"))
s = d["simulation"]
assert [x["particles"] for x in s["species"]] == [1000, 1000]
assert any("tracer" in w and "test particles" in w for w in s["warnings"])
assert s["species"][1]["msd"][2] > 0
'

# 5. request errors: status, problem type and the pointer to blame
expect() { # NAME STATUS POINTER JSON
    local name=$1 status=$2 pointer=$3
    echo "$4" >"$tmp/bad.json"
    "$bin/granmix" simulate "$tmp/bad.json" >"$tmp/bad.out" 2>/dev/null
    local rc=$?
    if [ "$rc" -ne 1 ]; then
        not_ok "$name" "exit $rc"
        return
    fi
    pycheck "$name" "
d = json.load(open(tmp + '/bad.out'))
assert d['status'] == $status, d
assert '$pointer' in [e['pointer'] for e in d.get('errors', [])], d
"
}
rest='"restitution": {"normal": 0.9, "tangential": 0.5}'
sp='"species": [{"mass": 1, "diameter": 1, "density": 0.01}], "times": [1], '"$rest"
expect "missing simulation: 400" 400 /simulation "{$sp}"
expect "simulation not an object: 400" 400 /simulation "{$sp, \"simulation\": 3}"
expect "unknown simulation field: 400" 400 /simulation/threads "{$sp, \"simulation\": {\"threads\": 2}}"
expect "particles as a string: 400" 400 /simulation/particles "{$sp, \"simulation\": {\"particles\": \"many\"}}"
expect "too few particles: 422" 422 /simulation/particles "{$sp, \"simulation\": {\"particles\": 50}}"
expect "too many replicas: 422" 422 /simulation/replicas "{$sp, \"simulation\": {\"replicas\": 65}}"
expect "a seed that is not an integer: 422" 422 /simulation/seed "{$sp, \"simulation\": {\"seed\": 1.5}}"
expect "a seed past 2^53: 422" 422 /simulation/seed "{$sp, \"simulation\": {\"seed\": 1e16}}"
expect "no times: 400" 400 /times "{\"species\": [{\"mass\": 1, \"diameter\": 1, \"density\": 0.01}], $rest, \"simulation\": {}}"
expect "a species too rare for the particles: 422" 422 /simulation/particles \
    '{"species": [{"mass": 1, "diameter": 1, "density": 0.01}, {"mass": 1, "diameter": 1, "density": 1e-6}], "times": [1], "restitution": {"normal": 0.9, "tangential": 0.5}, "simulation": {"particles": 1000}}'
expect "mixture errors are reported too: 422" 422 /species/0/mass \
    '{"species": [{"mass": -1, "diameter": 1, "density": 0.01}], "times": [1], "restitution": {"normal": 0.9, "tangential": 0.5}, "simulation": {"particles": 1000}}'

# 6. the server: same bytes as the CLI, and a refusal past its budget
port=
start server --compute-seconds 2 && port=$PORT
if [ -z "$port" ]; then
    not_ok "server starts" "$(head -c 300 "$tmp/server.log")"
else
    curl -s -H 'Content-Type: application/json' --data-binary @"$tmp/sim.json" "http://127.0.0.1:$port/v1/simulate" >"$tmp/http.out"
    if cmp -s "$tmp/http.out" "$tmp/sim.out"; then
        ok "POST /v1/simulate: the CLI's bytes"
    else
        not_ok "POST /v1/simulate: the CLI's bytes" "$(head -c 200 "$tmp/http.out")"
    fi
    big="{$base, \"simulation\": {\"particles\": 2000000, \"replicas\": 64}}"
    t0=$(date +%s.%N)
    code=$(curl -s -o "$tmp/big.out" -w '%{http_code}' -H 'Content-Type: application/json' --data-binary "$big" \
        "http://127.0.0.1:$port/v1/simulate")
    t1=$(date +%s.%N)
    pycheck "past the budget: 422 simulation-too-large before running" "
d = json.load(open(tmp + '/big.out'))
assert '$code' == '422' and d['type'].endswith('/simulation-too-large'), d
assert 'budget' in d['detail']
assert $t1 - $t0 < 1.5
"
fi

# 6b. the warm-up: collisions before the clocks start, then every velocity
#     and spin scaled by one factor back to the requested host temperature.
#     An HCS is invariant under that scaling, so a one-component gas
#     observed from its own cooling state starts at the requested T and
#     has the MSD of the run without warm-up within the errors; warmup 0 is
#     the request without it, byte for byte; a given start refuses it.
one='"species": [{"name": "g", "mass": 1, "diameter": 1, "density": 0.01}],
     "restitution": {"normal": 0.7, "tangential": 0.3}, "times": [0, 10, 40, 160]'
echo "{$one, \"simulation\": {\"particles\": 4000, \"replicas\": 8, \"seed\": 3}}" >"$tmp/w0.json"
echo "{$one, \"simulation\": {\"particles\": 4000, \"replicas\": 8, \"seed\": 3, \"warmup\": 0}}" >"$tmp/w00.json"
echo "{$one, \"simulation\": {\"particles\": 4000, \"replicas\": 8, \"seed\": 3, \"warmup\": 60}}" >"$tmp/w60.json"
for w in w0 w00 w60; do "$bin/granmix" simulate "$tmp/$w.json" >"$tmp/$w.out" 2>/dev/null; done
if [ -s "$tmp/w0.out" ] && cmp -s "$tmp/w0.out" "$tmp/w00.out"; then
    ok "warm-up 0: the bytes of a request without it"
else
    not_ok "warm-up 0: the bytes of a request without it"
fi
pycheck "warm-up 60: starts at the requested T_tr, echoed, more collisions, the same HCS MSD" '
a = json.load(open(tmp + "/w0.out"))
b = json.load(open(tmp + "/w60.out"))
sa, sb = a["simulation"], b["simulation"]
assert sb["warmup"] == 60 and "warmup" not in sa
assert sb["collisions"] > sa["collisions"] + 0.5 * 60 * 4000 * 8 * 0.99, (sa["collisions"], sb["collisions"])
T0 = sb["species"][0]["T_tr_series"][0]
assert abs(T0 / a["species"][0]["T_tr"] - 1) < 1e-12, T0
assert sb["species"][0]["msd"][0] == 0
for j in range(1, 4):
    x, y = sa["species"][0]["msd"][j], sb["species"][0]["msd"][j]
    e = (sa["species"][0]["msd_err"][j] ** 2 + sb["species"][0]["msd_err"][j] ** 2) ** 0.5
    assert abs(x - y) < 4.5 * e, (j, x, y, e)
# the warm-up did run: the spin ratio starts where the simulation settles,
# not at the theory value imposed at t = 0 without it
assert sb["species"][0]["T_rot_series"][0] != sa["species"][0]["T_rot_series"][0]
'
# In a mixture the scale is the first species' T_tr (that of an HCS
# request): after the warm-up the first species starts at it exactly and
# the others at the simulation's own ratios, which differ from the
# theory's imposed at t = 0 without warm-up.
echo "{$base, \"simulation\": {\"particles\": 3000, \"replicas\": 3, \"seed\": 11, \"warmup\": 100}}" >"$tmp/wmix.json"
"$bin/granmix" simulate "$tmp/wmix.json" >"$tmp/wmix.out" 2>/dev/null
pycheck "warm-up of a mixture: the first species starts at its requested T_tr" '
a = json.load(open(tmp + "/sim.out"))
b = json.load(open(tmp + "/wmix.out"))
s0, s1 = b["simulation"]["species"]
assert abs(s0["T_tr_series"][0] / b["species"][0]["T_tr"] - 1) < 1e-12, s0["T_tr_series"][0]
r_theory = a["simulation"]["species"][1]["T_tr_series"][0] / a["simulation"]["species"][0]["T_tr_series"][0]
r_warm = s1["T_tr_series"][0] / s0["T_tr_series"][0]
assert abs(r_warm / r_theory - 1) > 1e-6, (r_warm, r_theory)
'
echo '{"species": [{"name": "a", "mass": 1, "diameter": 1, "density": 0.01, "T_tr": 1, "T_rot": 1}],
      "restitution": {"normal": 0.8, "tangential": 0.4}, "times": [0, 5], "start": "given",
      "simulation": {"particles": 1000, "warmup": 10}}' >"$tmp/wg.json"
"$bin/granmix" simulate "$tmp/wg.json" >"$tmp/wg.out" 2>/dev/null
pycheck "a warm-up with a given start: 422 at /simulation/warmup" '
d = json.load(open(tmp + "/wg.out"))
assert d["status"] == 422 and d["errors"][0]["pointer"] == "/simulation/warmup", d
assert "start" in d["errors"][0]["detail"], d
'
for bad in '-1' '2.5' '"10"' '1e9'; do
    echo "{$one, \"simulation\": {\"particles\": 1000, \"warmup\": $bad}}" >"$tmp/wb.json"
    "$bin/granmix" simulate "$tmp/wb.json" >"$tmp/wb.out" 2>/dev/null
    pycheck "warmup $bad: refused at /simulation/warmup" '
d = json.load(open(tmp + "/wb.out"))
assert d["status"] in (400, 422) and d["errors"][0]["pointer"] == "/simulation/warmup", d
'
done

# 7. same seed, same bytes whatever the threads used.  The simulation runs
#    on as many threads as the processors it may use (at most one per
#    replica): a server under taskset -c 0 has one, under -c 0,1 two; the
#    refusal of a run past the budget names the thread count, which shows
#    that it did change.
# start_pinned NAME CPUS: the harness's start under taskset; sets PORT, PID
start_pinned() {
    local name=$1 cpus=$2
    GM_START_WRAP="taskset -c $cpus" start "$name" --compute-seconds 2 --access-log off
}
p1= p2=
if [ "$(nproc)" -ge 2 ] && command -v taskset >/dev/null &&
    start_pinned one 0 && p1=$PORT && pid1=$PID && start_pinned two 0,1 && p2=$PORT && pid2=$PID; then
    big="{$base, \"simulation\": {\"particles\": 2000000, \"replicas\": 64}}"
    for n in 1 2; do
        p=$p1; [ $n = 2 ] && p=$p2
        curl -s -H 'Content-Type: application/json' --data-binary @"$tmp/sim.json" \
            "http://127.0.0.1:$p/v1/simulate" >"$tmp/sim_t$n.out"
        curl -s -H 'Content-Type: application/json' --data-binary "$big" \
            "http://127.0.0.1:$p/v1/simulate" >"$tmp/huge_t$n.out"
    done
    stop "$pid1"
    stop "$pid2"
    if grep -q 'on 1 threads' "$tmp/huge_t1.out" && grep -q 'on 2 threads' "$tmp/huge_t2.out"; then
        ok "taskset -c 0: the simulation runs on 1 thread; -c 0,1: on 2"
    else
        not_ok "taskset -c 0: the simulation runs on 1 thread; -c 0,1: on 2" "$(head -c 300 "$tmp/huge_t1.out")"
    fi
    if cmp -s "$tmp/sim_t1.out" "$tmp/sim.out" && cmp -s "$tmp/sim_t2.out" "$tmp/sim.out"; then
        ok "same seed on 1 and on 2 threads: the same bytes"
    else
        not_ok "same seed on 1 and on 2 threads: the same bytes"
    fi
else
    not_ok "same seed on 1 and on 2 threads" "needs 2 processors, taskset (util-linux) and the server"
fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
