#!/usr/bin/env python3
"""Per-pair restitution through the command line (the server shares every
line): equal per-pair values give the bytes of the mixture-wide ones on
every endpoint (the simulation and a sweep included), differing values
change the answer, and every malformed pair is refused with its pointer.

    python3 tests/pairs/check.py BIN_DIR
Ends with "N passed, M failed"; exits non-zero on any failure."""
import copy
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))
from tally import Tally, granmix  # noqa: E402

BIN = os.path.join(sys.argv[1] if len(sys.argv) > 1 else "bin", "granmix")
TALLY = Tally()
check = TALLY.check


def run(args, req):
    return granmix(BIN, args, req)


BASE = {"species": [{"name": "glass", "mass": 1, "diameter": 1, "density": 0.02},
                    {"name": "steel", "mass": 3, "diameter": 1.4, "density": 0.01,
                     "inertia": 0.3},
                    {"name": "ice", "mass": 0.5, "diameter": 1.2, "density": 0.01}],
        "restitution": {"normal": 0.85, "tangential": 0.4},
        "times": [0.1, 3, 30, 300]}


def with_pairs(req, pairs):
    r = copy.deepcopy(req)
    r["restitution"]["pairs"] = pairs
    return r


ALL_EQUAL = [{"species": [a, b], "normal": 0.85, "tangential": 0.4}
             for a in range(3) for b in range(a, 3)]
BY_NAME = [{"species": ["steel", "glass"], "normal": 0.85},
           {"species": ["ice", "ice"], "tangential": 0.4}]

for endpoint in ("temperatures", "diffusion", "msd"):
    rc0, out0 = run([endpoint], BASE)
    for label, pairs in (("every pair by index", ALL_EQUAL), ("some by name", BY_NAME)):
        rc1, out1 = run([endpoint], with_pairs(BASE, pairs))
        check("%s: equal per-pair values (%s) give the same bytes" % (endpoint, label),
              rc0 == 0 and rc1 == 0 and out0 == out1, out1[:200])
    rc1, out1 = run(["--csv", endpoint], with_pairs(BASE, ALL_EQUAL))
    rc0, out0 = run(["--csv", endpoint], BASE)
    check("%s csv: equal per-pair values give the same bytes" % endpoint,
          rc0 == 0 and out0 == out1)

# different values change the answer, and symmetric order does not matter
diff_a = with_pairs(BASE, [{"species": ["glass", "steel"], "normal": 0.6, "tangential": 0.9}])
diff_b = with_pairs(BASE, [{"species": [1, 0], "normal": 0.6, "tangential": 0.9}])
_, oa = run(["msd"], diff_a)
_, ob = run(["msd"], diff_b)
_, o0 = run(["msd"], BASE)
check("a pair (glass, steel) and (1, 0) give the same bytes", oa == ob and oa != "")
check("a different pair value changes the answer", oa != o0)
da, d0 = json.loads(oa), json.loads(o0)
check("glass-steel more inelastic: every species' temperatures differ",
      all(da["species"][k]["T_tr"] != d0["species"][k]["T_tr"] for k in (1, 2)))

# the simulation: same bytes with equal pairs
sim = copy.deepcopy(BASE)
sim["simulation"] = {"particles": 600, "replicas": 2, "seed": 5}
rc0, s0 = run(["simulate"], sim)
rc1, s1 = run(["simulate"], with_pairs(sim, ALL_EQUAL))
check("simulate: equal per-pair values give the same bytes", rc0 == 0 and s0 == s1, s1[:200])
rc2, s2 = run(["simulate"], with_pairs(sim, [{"species": ["glass", "glass"], "normal": 0.3}]))
check("simulate: a per-pair value changes the simulated temperatures",
      rc2 == 0 and json.loads(s2)["simulation"]["species"][0]["T_tr_series"]
      != json.loads(s0)["simulation"]["species"][0]["T_tr_series"])

# a sweep whose axis points into the pairs
sweep = {"endpoint": "temperatures",
         "base": with_pairs({k: v for k, v in BASE.items() if k != "times"},
                            [{"species": ["glass", "steel"], "normal": 0.5}]),
         "axes": [{"path": "/restitution/pairs/0/normal", "values": [0.5, 0.85]}]}
rc, out = run(["sweep"], sweep)
ok = rc == 0
if ok:
    pts = json.loads(out)["points"]
    _, plain = run(["temperatures"], {k: v for k, v in BASE.items() if k != "times"})
    pl = json.loads(plain)
    # the sweep starts each HCS solve from its neighbour's: equal to 1e-12, not bytes
    def close(a, b):
        return all(abs(x[f] - y[f]) <= 1e-12 * abs(y[f]) for x, y in zip(a, b, strict=True)
                   for f in ("T_tr", "T_rot", "cooling_rate_tr", "tau_v", "D"))
    ok = (len(pts) == 2 and close(pts[1]["response"]["species"], pl["species"])
          and not close(pts[0]["response"]["species"], pl["species"]))
check("sweep over /restitution/pairs/0/normal: 0.85 is the mixture-wide answer", ok, out[:300])


def refused(name, pairs, pointer, words, status=422):
    rc, out = run(["temperatures"], with_pairs(BASE, pairs))
    try:
        d = json.loads(out)
        errs = {e["pointer"]: e["detail"] for e in d.get("errors", [])}
    except ValueError:
        d, errs = {}, {}
    good = rc == 1 and d.get("status") == status and pointer in errs and all(
        w in errs[pointer] for w in words)
    check("refused: %s -> %s" % (name, pointer), good, out[:300])


refused("a pair listed twice", [{"species": ["glass", "steel"], "normal": 0.5},
                                {"species": ["glass", "steel"], "normal": 0.6}],
        "/restitution/pairs/1/species", ["already set by /restitution/pairs/0"])
refused("a pair in both orders", [{"species": ["glass", "steel"], "normal": 0.5},
                                  {"species": [1, "glass"], "tangential": 0.6}],
        "/restitution/pairs/1/species", ["other order"])
refused("a self pair twice", [{"species": [2, 2], "normal": 0.5},
                              {"species": ["ice", "ice"], "normal": 0.6}],
        "/restitution/pairs/1/species", ["already set"])
refused("an unknown name", [{"species": ["glass", "gold"], "normal": 0.5}],
        "/restitution/pairs/0/species/1", ["gold", "names no species"])
refused("an index out of range", [{"species": [0, 3], "normal": 0.5}],
        "/restitution/pairs/0/species/1", ["0 to 2"])
refused("a fractional index", [{"species": [0.5, 1], "normal": 0.5}],
        "/restitution/pairs/0/species/0", ["index"])
refused("normal out of range", [{"species": [0, 1], "normal": 1.5}],
        "/restitution/pairs/0/normal", ["[0, 1]"])
refused("tangential out of range", [{"species": [0, 1], "tangential": -2}],
        "/restitution/pairs/0/tangential", ["[-1, 1]"])
refused("a pair that sets nothing", [{"species": [0, 1]}], "/restitution/pairs/0",
        ["sets nothing"])
refused("one species only", [{"species": [0], "normal": 0.5}], "/restitution/pairs/0/species",
        ["two species"], 400)
refused("an unknown field", [{"species": [0, 1], "normal": 0.5, "rolling": 0.1}],
        "/restitution/pairs/0/rolling", ["unknown field"], 400)
refused("pairs not an array", {"species": [0, 1]}, "/restitution/pairs", ["an array"], 400)
refused("a species member of the wrong type", [{"species": [0, True], "normal": 0.5}],
        "/restitution/pairs/0/species/1", ["name", "index"], 400)

TALLY.finish()
