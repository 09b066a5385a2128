#!/usr/bin/env bash
# The granmix command line: options, exit codes, input from a file or stdin,
# results and problem documents.  Uses $GM_BIN/granmix and tests/cases/.
# Ends with "N passed, M failed"; exits non-zero on any failure.
set -u

here=$(cd "$(dirname "$0")" && pwd)
cases="$here/../cases"
bin="${GM_BIN:-$here/../../bin}/granmix"
py=/usr/bin/python3
[ -x "$py" ] || py=python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

passed=0
failed=0
ok() { passed=$((passed + 1)); echo "ok   $1"; }
no() { failed=$((failed + 1)); echo "FAIL $1${2:+: $2}"; }

# run NAME EXPECTED_STATUS CMD...: runs CMD with stdout/stderr to files.
run() {
    local name=$1 want=$2
    shift 2
    "$@" >"$tmp/out" 2>"$tmp/err"
    local rc=$?
    if [ "$rc" -eq "$want" ]; then return 0; fi
    no "$name" "exit $rc, expected $want; stderr: $(head -c 300 "$tmp/err")"
    return 1
}

# runq EXPECTED_STATUS CMD...: like run, silent (the caller reports).
runq() {
    local want=$1
    shift
    "$@" >"$tmp/out" 2>"$tmp/err"
    [ "$?" -eq "$want" ]
}

# pycheck NAME FILE CODE: runs python CODE with d = the parsed JSON of FILE.
pycheck() {
    local name=$1 file=$2 code=$3
    if "$py" -c "import json,sys
d = json.load(open(sys.argv[1]))
$code" "$file" 2>"$tmp/pyerr"; then
        ok "$name"
    else
        no "$name" "$(tail -n 3 "$tmp/pyerr")"
    fi
}

# 1. --help: usage with the endpoints, an example and the units
if runq 0 "$bin" --help && grep -q "usage: granmix" "$tmp/out" \
    && grep -q "temperatures" "$tmp/out" && grep -q "msd" "$tmp/out" \
    && grep -q "Example" "$tmp/out" && grep -qi "k_B = 1" "$tmp/out"; then
    ok "--help"
else
    no "--help" "usage text incomplete"
fi

# 2. --version
if runq 0 "$bin" --version && grep -Eq '^granmix [0-9]+\.[0-9]+\.[0-9]+' "$tmp/out"; then
    ok "--version"
else
    no "--version" "$(cat "$tmp/out")"
fi

# 3. usage errors: exit 2, message on stderr, nothing on stdout
usage_ok=1
for args in "" "nonsense" "--frobnicate msd" "msd a b"; do
    # shellcheck disable=SC2086
    "$bin" $args </dev/null >"$tmp/out" 2>"$tmp/err"
    rc=$?
    if [ "$rc" -ne 2 ] || [ -s "$tmp/out" ] || [ ! -s "$tmp/err" ]; then
        usage_ok=0
        echo "  usage error '$args': exit $rc"
    fi
done
"$bin" msd "$tmp/does-not-exist.json" >"$tmp/out" 2>"$tmp/err"
rc=$?
[ "$rc" -eq 2 ] && [ -s "$tmp/err" ] || usage_ok=0
[ $usage_ok -eq 1 ] && ok "usage errors exit 2" || no "usage errors exit 2"

# 4. a valid msd request from a file: JSON with the expected keys
if run "msd from file" 0 "$bin" msd "$cases/fig1_ternary.json"; then
    cp "$tmp/out" "$tmp/fig1.json"
    pycheck "msd from file" "$tmp/fig1.json" '
assert list(d) == ["species", "cooling_rate", "tau0", "times", "msd_total", "meta"], list(d)
assert len(d["species"]) == 3
for s in d["species"]:
    assert list(s) == ["name", "T_tr", "T_rot", "cooling_rate_tr", "cooling_rate_rot", "tau_v", "D", "msd"], list(s)
    assert len(s["msd"]) == 41
assert d["times"][0] == 0.01 and d["times"][-1] == 1e6
assert len(d["msd_total"]) == 41
assert all(b > a for a, b in zip(d["msd_total"], d["msd_total"][1:]))
m = d["meta"]
assert m["endpoint"] == "msd" and m["method"] == "closed-form" and m["start"] == "hcs"
assert d["species"][0]["T_tr"] == 1
assert d["tau0"] > 0
'
fi

# 5. stdin and "-" give the same bytes as the file
"$bin" msd <"$cases/fig1_ternary.json" >"$tmp/stdin.json" 2>/dev/null
"$bin" msd - <"$cases/fig1_ternary.json" >"$tmp/dash.json" 2>/dev/null
if cmp -s "$tmp/stdin.json" "$tmp/fig1.json" && cmp -s "$tmp/dash.json" "$tmp/fig1.json"; then
    ok "stdin and - equal the file"
else
    no "stdin and - equal the file"
fi

# 6. the body is printed with exactly one trailing newline
if [ "$(tail -c 1 "$tmp/fig1.json" | od -An -c | tr -d ' ')" = '\n' ] \
    && [ "$(tail -c 2 "$tmp/fig1.json" | head -c 1)" = "}" ]; then
    ok "one trailing newline"
else
    no "one trailing newline"
fi

# 7. every case file works for every endpoint; smooth: T_rot is null
all_ok=1
for f in "$cases"/*.json; do
    for e in temperatures diffusion msd; do
        if ! "$bin" "$e" "$f" >"$tmp/case.json" 2>"$tmp/err"; then
            all_ok=0
            echo "  $e $(basename "$f"): $(head -c 300 "$tmp/case.json")"
        fi
    done
done
"$bin" temperatures "$cases/smooth.json" >"$tmp/smooth.json"
[ $all_ok -eq 1 ] && pycheck "all cases, smooth has null T_rot" "$tmp/smooth.json" '
for s in d["species"]:
    assert s["T_rot"] is None and s["cooling_rate_rot"] is None and s["T_rot_series"] is None
    assert len(s["T_tr_series"]) == 11
' || no "all cases, smooth has null T_rot"

# 8. given start: ODE path, no HCS
"$bin" temperatures "$cases/given_start.json" >"$tmp/given.json"
pycheck "given start" "$tmp/given.json" '
m = d["meta"]
assert m["start"] == "given" and m["method"] == "ode" and m["hcs"] is None
assert isinstance(m["ode_steps"], int)
assert d["cooling_rate"] is None and d["tau0"] is None
assert d["species"][0]["T_tr_series"][0] == 1
'

# 9. an invalid request: exit 1 and a problem document
echo '{"species":[{"mass":-1,"diameter":1,"density":1,"colour":"red"}],"restitution":{"normal":2,"tangential":0}}' \
    >"$tmp/bad.json"
if run "invalid request" 1 "$bin" temperatures "$tmp/bad.json"; then
    pycheck "invalid request" "$tmp/out" '
assert d["status"] == 400 and d["type"] == "/problems/invalid-request", d
p = [e["pointer"] for e in d["errors"]]
assert "/species/0/mass" in p and "/species/0/colour" in p and "/restitution/normal" in p, p
assert set(d) >= {"type", "title", "status", "detail", "errors"}
'
fi

# 10. not JSON, and msd without times
if printf '{"species": [1,]}' | runq 1 "$bin" msd \
    && grep -q '"type":"/problems/invalid-json"' "$tmp/out" \
    && echo '{"species":[{"mass":1,"diameter":1,"density":0.01}],"restitution":{"normal":0.5,"tangential":0}}' \
        | runq 1 "$bin" msd \
    && grep -q '"pointer":"/times"' "$tmp/out"; then
    ok "invalid JSON and missing times"
else
    no "invalid JSON and missing times" "$(head -c 300 "$tmp/out")"
fi

# 11. a body over 8 MiB: a 413 problem document, exit 1
if head -c $((8 * 1024 * 1024 + 1)) /dev/zero | tr '\0' ' ' | runq 1 "$bin" msd \
    && grep -q '"status":413' "$tmp/out"; then
    ok "body over 8 MiB"
else
    no "body over 8 MiB" "$(head -c 300 "$tmp/out")"
fi

# 12. --csv: a table with a header and one row per time
if runq 0 "$bin" --csv msd "$cases/fig1_ternary.json" \
    && [ "$(head -n 1 "$tmp/out")" = "t,msd[m1],msd[m100],msd[m500],msd_total" ] \
    && [ "$(wc -l <"$tmp/out")" -eq 42 ]; then
    ok "csv"
else
    no "csv" "$(head -n 2 "$tmp/out")"
fi

# --compute-seconds: the request's budget, as granmixd's option
for bad in x 0 -1 4000 ""; do
    if run "--compute-seconds '$bad' is refused" 2 "$bin" --compute-seconds "$bad" temperatures \
        "$cases/one_species.json"; then
        if grep -q -- "--compute-seconds needs seconds in \[0.001, 3600\]" "$tmp/err"; then
            ok "--compute-seconds '$bad' is refused with the allowed range"
        else
            no "--compute-seconds '$bad' message" "$(head -c 200 "$tmp/err")"
        fi
    fi
done
"$py" -c 'import json,sys; r=json.load(open(sys.argv[1])); r["model"]="extended"; print(json.dumps(r))' \
    "$cases/fig1_ternary.json" >"$tmp/fig1_ext.json"
"$bin" --compute-seconds 0.001 temperatures "$tmp/fig1_ext.json" >"$tmp/out" 2>"$tmp/err"
rc=$?
if [ "$rc" -ne 0 ] && grep -q '"/problems/budget-exceeded"' "$tmp/out"; then
    ok "--compute-seconds 0.001: the extended Fig. 1 answers the budget-exceeded problem (exit $rc)"
else
    no "--compute-seconds 0.001" "exit $rc: $(head -c 200 "$tmp/out")"
fi
if run "--compute-seconds 60 answers" 0 "$bin" --compute-seconds 60 temperatures "$tmp/fig1_ext.json" &&
    cmp -s "$tmp/out" <("$bin" temperatures "$tmp/fig1_ext.json"); then
    ok "--compute-seconds 60: the same bytes as the default budget"
else
    no "--compute-seconds 60: the same bytes as the default budget"
fi

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
