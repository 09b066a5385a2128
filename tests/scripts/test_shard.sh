#!/usr/bin/env bash
# Sweeps of simulations and sharded sweeps: every point of an
# "endpoint": "simulate" sweep is the bytes of `granmix simulate` for its
# request; `granmix sweep --shard K/N` + `granmix merge` give the bytes of
# the whole sweep in JSON, CSV and NDJSON (a simulate sweep over two axes,
# a continued diffusion sweep, more shards than points, shards in any
# order); merge refuses shards that are not the N of one sweep;
# POST /v1/sweep streams the same simulate sweep and budgets its points.
# About 15 s.  Ends with "N passed, M failed"; exits non-zero on failure.
set -u
. "$(dirname "$0")/../http/harness.sh"
bin=$GM_BIN

cat >"$tmp/sim.json" <<'JSON'
{"endpoint": "simulate",
 "base": {"species": [{"name": "light", "mass": 1, "diameter": 1, "density": 0.01},
                      {"name": "heavy", "mass": 4, "diameter": 1.5, "density": 0.005}],
          "restitution": {"normal": 0.8, "tangential": 0.4},
          "times": [0, 5, 50],
          "simulation": {"particles": 1000, "replicas": 2, "seed": 11}},
 "axes": [{"path": "/restitution/normal", "values": [0.7, 0.8, 0.9]},
          {"path": "/simulation/seed", "values": [1, 2]}]}
JSON
# continuation matters here: each point starts from its neighbour's HCS
cat >"$tmp/dif.json" <<'JSON'
{"endpoint": "diffusion",
 "base": {"species": [{"name": "a", "mass": 1, "diameter": 1, "density": 0.01},
                      {"name": "b", "mass": 50, "diameter": 3, "density": 0.002},
                      {"name": "c", "mass": 5, "diameter": 2, "density": 0}],
          "restitution": {"normal": 0.9, "tangential": 0.9},
          "times": {"from": 0.1, "to": 100, "points": 5}},
 "axes": [{"path": "/restitution/tangential", "from": 0.9, "to": -0.95, "points": 6},
          {"path": "/species/1/mass", "values": [20, 50]}]}
JSON

# 1. a simulate sweep: each point is granmix simulate's answer (without
# continuation, whose guesses change the theory's HCS at round-off)
sed 's/"endpoint": "simulate",/"endpoint": "simulate", "continuation": false,/' "$tmp/sim.json" \
    >"$tmp/sim-nc.json"
"$bin/granmix" sweep "$tmp/sim-nc.json" >"$tmp/sim.out"
check "simulate sweep: every point is granmix simulate's bytes for its request" \
    "$PY" - "$tmp" "$bin/granmix" <<'PY'
import json, subprocess, sys
tmp, granmix = sys.argv[1], sys.argv[2]
req = json.load(open(tmp + "/sim.json"))
text = open(tmp + "/sim.out").read()
out = json.loads(text)
points = out["points"]
assert len(points) == 6 and out["meta"]["succeeded"] == 6, out["meta"]
assert out["meta"]["endpoint"] == "simulate"
for pt in points:
    base = json.loads(json.dumps(req["base"]))
    base["restitution"]["normal"] = pt["values"][0]
    base["simulation"]["seed"] = pt["values"][1]
    one = subprocess.run([granmix, "simulate"], input=json.dumps(base), capture_output=True,
                         text=True, check=True).stdout.strip()
    # the point's response, cut out of the sweep's bytes
    start = text.index('"response":', text.index('"index":[%d,%d]' % tuple(pt["index"]))) + 11
    got = text[start:start + len(one)]
    assert got == one, pt["index"]
    assert pt["response"]["simulation"]["seed"] == pt["values"][1]
PY

# 2. shards: merged bytes are the whole sweep's
shards() { # NAME FILE N FORMAT-OPTION...
    local name=$1 file=$2 n=$3
    shift 3
    "$bin/granmix" "$@" sweep "$file" >"$tmp/$name.whole" || return 1
    local list=()
    for k in $(seq "$n"); do
        "$bin/granmix" "$@" sweep --shard "$k/$n" "$file" >"$tmp/$name.$k" || return 1
        list=("$tmp/$name.$k" "${list[@]}") # last shard first: order does not matter
    done
    "$bin/granmix" merge "${list[@]}" >"$tmp/$name.merged" || return 1
    cmp -s "$tmp/$name.whole" "$tmp/$name.merged"
}
for fmt in json csv ndjson; do
    opt=()
    [ "$fmt" = json ] || opt=(--"$fmt")
    check "simulate sweep, 4 shards, $fmt: merged bytes are the whole sweep's" \
        shards "sim-$fmt" "$tmp/sim.json" 4 "${opt[@]}"
    check "continued diffusion sweep, 5 shards, $fmt: merged bytes are the whole sweep's" \
        shards "dif-$fmt" "$tmp/dif.json" 5 "${opt[@]}"
done
check "one shard: the whole sweep" shards one "$tmp/dif.json" 1
check "more shards than points (empty shards): the whole sweep" shards many "$tmp/sim.json" 9 --csv
check "a shard holds only its points" "$PY" - "$tmp" <<'PY'
import json, sys
tmp = sys.argv[1]
lines = open(tmp + "/dif-ndjson.2").read().splitlines()
head, tail = json.loads(lines[0])["granmix_shard"], json.loads(lines[-1])["granmix_shard_end"]
assert (head["shard"], head["of"], head["points"]) == (2, 5, 12), head
pts = [json.loads(l) for l in lines[2:-2]]
assert [p["index"] for p in pts] == [[1, 0], [1, 1]], [p["index"] for p in pts]
assert tail["done"] == 2 and tail["succeeded"] == 2, tail
PY

# 3. merge refuses what is not one sweep's N shards (exit 2, a reason)
refuse() { # NAME PATTERN FILES...
    local name=$1 pattern=$2
    shift 2
    "$bin/granmix" merge "$@" >"$tmp/refused.out" 2>"$tmp/refused.err"
    local rc=$?
    if [ "$rc" -eq 2 ] && [ ! -s "$tmp/refused.out" ] && grep -q "$pattern" "$tmp/refused.err"; then
        ok "merge refuses $name"
    else
        not_ok "merge refuses $name" "exit $rc: $(head -c 200 "$tmp/refused.err")"
    fi
}
refuse "a missing shard" "but 3 files were given" "$tmp"/sim-json.{1,2,3}
refuse "a shard given twice" "given twice" "$tmp"/sim-json.{1,2,2,4}
refuse "shards of two sweeps" "not a shard of the same sweep" \
    "$tmp/sim-json.1" "$tmp/sim-csv.2" "$tmp/sim-json.3" "$tmp/sim-json.4"
head -c 2000 "$tmp/sim-json.3" >"$tmp/cut"
refuse "a shard cut short" "cut short\|damaged" "$tmp/sim-json.1" "$tmp/sim-json.2" "$tmp/cut" \
    "$tmp/sim-json.4"
refuse "a file that is no shard" "not a shard" "$tmp/sim.json"
"$bin/granmix" sweep --shard 5/4 "$tmp/sim.json" >/dev/null 2>&1
check "--shard 5/4 is a usage error" test $? -eq 2

# 4. the server: the same simulate sweep, streamed, and its budget
start main || exit 1
code=$(req simj -H 'Content-Type: application/json' --data-binary @"$tmp/sim.json" "http://127.0.0.1:$PORT/v1/sweep")
check "POST /v1/sweep simulate: 200, the CLI's bytes" \
    bash -c "[ $code = 200 ] && cmp -s '$tmp/simj.b' '$tmp/sim-json.whole'"
code=$(req simn -H 'Content-Type: application/json' -H 'Accept: application/x-ndjson' --data-binary @"$tmp/sim.json" \
    "http://127.0.0.1:$PORT/v1/sweep")
check "POST /v1/sweep simulate, NDJSON: streamed, the CLI's bytes" \
    bash -c "[ $code = 200 ] && cmp -s '$tmp/simn.b' '$tmp/sim-ndjson.whole' &&
             grep -qi 'transfer-encoding: chunked' '$tmp/simn.h'"
sed 's/"particles": 1000/"particles": 2000000/' "$tmp/sim.json" >"$tmp/big.json"
start budget --compute-seconds 0.5 || exit 1
code=$(req big -H 'Content-Type: application/json' --data-binary @"$tmp/big.json" "http://127.0.0.1:$PORT/v1/sweep")
check "a sweep of simulations past the budget: 200, each point refused before it runs" \
    "$PY" - "$tmp/big.b" "$code" <<'PY'
import json, sys
assert sys.argv[2] == "200", sys.argv[2]
d = json.load(open(sys.argv[1]))
errs = [p["error"] for p in d["points"]]
assert len(errs) == 6 and d["meta"]["failed"] == 6, d["meta"]
assert all(e["status"] in (422, 503) for e in errs), [e["status"] for e in errs]
assert any(e["type"].endswith("simulation-too-large") for e in errs), errs[0]
PY

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
