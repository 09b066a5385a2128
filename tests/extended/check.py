#!/usr/bin/env python3
"""The extended model through the command line, against an independent
re-implementation of its formula (docs/theory.md, section 2; written here in
plain Python, with the Maxwellian spin average by Simpson quadrature rather
than the closed form of core/extended.c).

Checks: "model": "paper" gives the bytes of a request without "model"; the
extended answer's tau_v, D and MSD are as the formula says (1e-9 relative),
built on the answer's own temperatures (the non-Maxwellian HCS, checked on
its own by check_hcs.py) with the paper's tau_v at them, on rough
mixtures, binaries, a tracer and per-pair values; smooth and q = 0
mixtures give the paper's memory at those temperatures times the
second-Sonine factor.  That
factor (docs/theory.md, section 2b) is re-implemented here with numpy and
other quadrature rules than core/sonine2.c (4-point and 3-point
Gauss-Hermite in all three components, 6 polar angles and 3 azimuths off
the symmetric positions over the contact vector, 32 radial points): the
Gauss rules are exact for its polynomial parts, the three azimuths only by
its symmetry about u, which the agreement therefore checks.  Ends with "N passed, M failed"."""
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))
from tally import Tally, granmix  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from extended_ref import (closure_tau_v, extended_taus, msd_hcs, pair_consts, pair_tables,  # noqa: E402
                          sonine2_factor)

BIN = os.path.join(sys.argv[1] if len(sys.argv) > 1 else "bin", "granmix")
TALLY = Tally()
check = TALLY.check


def run(endpoint, req):
    return granmix(BIN, [endpoint], req)


def paper_tau_v(req, sk):
    """The paper's tau_v (eqs. tauvconst, tausum) at the temperatures of the
    answer's species list sk (the extended model's own HCS)."""
    n, m, sig, dens, q, eps, beta, phi, s2 = pair_tables(req)
    out = []
    for k in range(n):
        inv = 0.0
        for i in range(n):
            a, b, pre = pair_consts(req, None, k, i)
            al, et = a * m[k], b * m[k]
            th = sk[k]["T_tr"] / m[k] + sk[i]["T_tr"] / m[i]
            nu = 4 * math.sqrt(2 * math.pi) / 3 * pre * math.sqrt(th)
            rot = sum(sk[j]["T_rot"] / (m[j] * q[j]) for j in (k, i)
                      if sk[j]["T_rot"] is not None and q[j] > 0)
            inv += 0.5 * nu / (m[k] * sk[k]["T_tr"]) * ((al * al + et * et) * th + et * et * rot)
        out.append(1 / inv)
    return out


def closure_served(ex):
    """Whether the answer's HCS is the mixture of Maxwellians (its groups say)."""
    return any(s["groups"].get("mixture_of_maxwellians") == 1 for s in ex["meta"]["model"]["species"])


def memory_basis(req, ex):
    """The extended answer's temperatures and cooling rate with the paper's
    tau_v at them (or, where the HCS is the mixture of Maxwellians, the drag
    of that state): what the extended memory is built on."""
    taus = closure_tau_v(req, ex) if closure_served(ex) else paper_tau_v(req, ex["species"])
    return {"cooling_rate": ex["cooling_rate"], "tau0": ex["tau0"],
            "species": [dict(s, tau_v=t) for s, t in zip(ex["species"], taus, strict=True)]}


def sp(name, m, s, n, **kw):
    d = {"name": name, "mass": m, "diameter": s, "density": n}
    d.update(kw)
    return d


TIMES = [0.5, 20.0, 300.0, 5000.0]
CASES = {
    "one species eps 0.9 beta 0.5": {"species": [sp("g", 1, 1, 0.01)],
                                     "restitution": {"normal": 0.9, "tangential": 0.5}},
    "elastic rough": {"species": [sp("g", 1, 1, 0.01)],
                      "restitution": {"normal": 1, "tangential": 1}},
    "Fig. 1 ternary": {"species": [sp("m1", 1, 1, 0.001), sp("m100", 100, 100 ** (1 / 3), 0.001),
                                   sp("m500", 500, 500 ** (1 / 3), 0.001)],
                       "restitution": {"normal": 0.5, "tangential": 0.5}},
    "Fig. 2 at beta -0.5 (the coupled mixture of Maxwellians)": {
        "species": [sp("m1", 1, 1, 0.001), sp("m100", 100, 100 ** (1 / 3), 0.001),
                    sp("m500", 500, 500 ** (1 / 3), 0.001)],
        "restitution": {"normal": 0.5, "tangential": -0.5}},
    "heavy rough tracer": {"species": [sp("gas", 1, 1, 0.01), sp("tr", 100, 2, 0)],
                           "restitution": {"normal": 0.9, "tangential": 0.5}},
    "per-pair binary, dilute": {"species": [sp("a", 1, 1, 0.02), sp("b", 3, 1.4, 0.01, inertia=0.3)],
                                "restitution": {"normal": 0.85, "tangential": 0.2,
                                                "pairs": [{"species": ["a", "b"], "normal": 0.7,
                                                           "tangential": 0.9}]},
                                "pair_correlation": "dilute"},
}
SAME = {
    "smooth (beta = -1)": {"species": [sp("a", 1, 1, 0.01), sp("b", 4, 1.5, 0.005)],
                           "restitution": {"normal": 0.8, "tangential": -1}},
    "q = 0 everywhere": {"species": [sp("a", 1, 1, 0.01, inertia=0), sp("b", 4, 1.5, 0.005, inertia=0)],
                         "restitution": {"normal": 0.8, "tangential": 0.5}},
}

paths, families = set(), set()
for name, base in CASES.items():
    req = dict(base)
    req["times"] = TIMES
    rc0, out0 = run("msd", req)
    rc1, out1 = run("msd", dict(req, model="paper"))
    check("%s: \"model\": \"paper\" gives the bytes of the default" % name,
          rc0 == 0 and out0 == out1)
    th = json.loads(out0)
    rc2, out2 = run("msd", dict(req, model="extended"))
    ex = json.loads(out2)
    check("%s: the extended answer has one cooling rate (its own HCS, check_hcs.py)" % name,
          rc2 == 0 and all(x["cooling_rate_tr"] == ex["cooling_rate"] for x in ex["species"]))
    th = memory_basis(req, ex)
    paths.add(closure_served(ex))
    families.add(ex["meta"]["hcs"]["closure"])
    want = extended_taus(req, th, closure=ex if closure_served(ex) else None)
    worst = 0.0
    kinetic = [s["source"] == "kinetic_tracer" for s in ex["meta"]["model"]["species"]]
    for k, (tau, tp, tq) in enumerate(want):
        if kinetic[k]:  # a tracer from its own kinetic equation: no closure (test_tracer_hcs.c)
            continue
        f2 = sonine2_factor(req, th, k)
        tau, tp, tq = tau * f2, tp * f2, tq * f2
        s = ex["species"][k]
        Tm = s["T_tr"] / req["species"][k]["mass"]
        worst = max(worst, abs(s["tau_v"] / tau - 1), abs(s["D"] / (Tm * tau) - 1))
        for j, t in enumerate(TIMES):
            m_want = (msd_hcs(t, Tm * tp, tp, ex["tau0"]) + 2 * msd_hcs(t, Tm * tq, tq, ex["tau0"])) / 3
            worst = max(worst, abs(s["msd"][j] / m_want - 1))
    check("%s: tau_v, D and MSD as the independent formula (worst %.1e%s)"
          % (name, worst, ", the hosts; the tracers from their kinetic equation" if any(kinetic) else ""),
          worst < 1e-9 and not all(kinetic), "%.3g" % worst)
    check("%s: the tracers, and only they, are solved from their kinetic equation" % name,
          kinetic == [s["density"] == 0 for s in req["species"]] and
          (ex["meta"]["hcs"].get("tracers") == "kinetic_monte_carlo") == any(kinetic),
          str(kinetic))
    pa = json.loads(out0)
    changed = any(abs(a["D"] / b["D"] - 1) > 1e-6 for a, b in zip(pa["species"], ex["species"]))
    check("%s: the extended D differs from the paper's (rough, spinning)" % name, changed)

check("the cases reach both HCS states of the extended model (the mixture of Maxwellians and "
      "the cumulant theory)", paths == {True, False}, str(paths))
check("the cases reach both families of the mixture of Maxwellians (%s)" % sorted(families),
      {"lognormal_mixture", "coupled_mixture"} <= families)

for name, base in SAME.items():
    req = dict(base)
    req["times"] = TIMES
    _, a = run("msd", req)
    _, b = run("msd", dict(req, model="extended"))
    da, db = json.loads(a), json.loads(b)
    base_b = memory_basis(req, db)
    worst = 0.0
    for k, (x, y) in enumerate(zip(base_b["species"], db["species"], strict=True)):
        f2 = sonine2_factor(req, base_b, k)
        Tm = x["T_tr"] / req["species"][k]["mass"]
        worst = max(worst, abs(y["tau_v"] / (x["tau_v"] * f2) - 1),
                    abs(y["D"] / (Tm * x["tau_v"] * f2) - 1))
        tau = x["tau_v"] * f2
        for j, t in enumerate(TIMES):
            worst = max(worst, abs(y["msd"][j] / msd_hcs(t, Tm * tau, tau, db["tau0"]) - 1))
    check("%s: the paper's memory at the extended temperatures times the second-Sonine factor "
          "(worst %.1e)" % (name, worst), worst < 1e-9, "%.3g" % worst)

TALLY.finish()
