#!/usr/bin/env python3
"""The extended model from a given start, through the command line, against
an independent integration (docs/theory.md, section 2d).

The temperatures are integrated here with scipy (DOP853) from the rates of
the mpmath reference (tests/ref/reference.py), the extended memory factor is
taken from the plain-Python formulas of extended_ref.py at the instantaneous
temperatures (on a grid of times, spline-interpolated), and the MSD integral
of eq. R2,
    <R_k^2(t)> = 6 int_0^t f D_k(t1) (1 - e^-(tau_k(t) - tau_k(t1)) / (f tauhat_k(t1))) dt1,
is done by adaptive quadrature, once for the memory along the spin and once
across it (weights 1/3, 2/3).  None of it shares code with core/evolve.c.
Checks: the series against this integration; the extended answer differs
from the paper's; started at the HCS it is the HCS answer.
Ends with "N passed, M failed"."""
import json
import math
import os
import sys

import numpy as np
from scipy.integrate import quad, solve_ivp
from scipy.interpolate import CubicSpline

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
sys.path.insert(0, os.path.join(here, "..", "ref"))
from extended_ref import extended_taus, sonine2_factor  # noqa: E402
import reference as R  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))
from tally import Tally, granmix  # noqa: E402

BIN = os.path.join(sys.argv[1] if len(sys.argv) > 1 else "bin", "granmix")
TALLY = Tally()
check = TALLY.check


def run(endpoint, req):
    return granmix(BIN, [endpoint], req)


def independent(req, times):
    """tau_v, D and MSD series of the extended model from req's given start."""
    mix = R.Mixture(req)
    n = mix.N
    rot = [k for k in range(n) if mix.rot[k]]

    def state(y):
        Ttr = [R.mpf(math.exp(y[k])) for k in range(n)]
        Trot = [None] * n
        for j, k in enumerate(rot):
            Trot[k] = R.mpf(math.exp(y[n + j]))
        return Ttr, Trot

    def rhs(t, y):
        Ttr, Trot = state(y)
        f = [-float(mix.xi_tr(k, Ttr, Trot)) for k in range(n)]
        f += [-float(mix.xi_rot(k, Ttr, Trot)) for k in rot]
        return f

    sp = req["species"]
    y0 = [math.log(s["T_tr"]) for s in sp] + [math.log(sp[k]["T_rot"]) for k in rot]
    t_end = max(times)
    sol = solve_ivp(rhs, (0, t_end), y0, method="DOP853", rtol=1e-12, atol=1e-13,
                    dense_output=True)
    assert sol.success, sol.message

    def paper_at(t):
        """th (as a paper answer) and the rotational rates at time t."""
        Ttr, Trot = state(sol.sol(t))
        sps = []
        for k in range(n):
            sps.append({"T_tr": float(Ttr[k]), "T_rot": None if Trot[k] is None else float(Trot[k]),
                        "tau_v": float(mix.tauv(k, Ttr, Trot))})
        xr = [float(mix.xi_rot(k, Ttr, Trot)) if mix.rot[k] else 0.0 for k in range(n)]
        return {"species": sps, "cooling_rate": None}, xr

    # the memory factor (whole, along, across the spin) on a grid, splined
    grid = np.concatenate(([0.0], np.geomspace(1e-4 * t_end, t_end, 64)))
    fac = np.zeros((3, n, len(grid)))
    for j, t in enumerate(grid):
        th, xr = paper_at(t)
        taus = extended_taus(req, th, xi_rot=xr)
        for k in range(n):
            f2 = sonine2_factor(req, th, k)
            tv = th["species"][k]["tau_v"]
            tau, tp, tq = taus[k]
            fac[0, k, j] = tau * f2 / tv
            fac[1, k, j] = tp * f2 / tv
            fac[2, k, j] = tq * f2 / tv
    spl = [[CubicSpline(grid, fac[p, k]) for k in range(n)] for p in range(3)]
    # the paper's tau_v and T_tr along the solution, splined in ln (smooth)
    lt = np.zeros((2, n, len(grid)))
    for j, t in enumerate(grid):
        th, _ = paper_at(t)
        for k in range(n):
            lt[0, k, j] = math.log(th["species"][k]["tau_v"])
            lt[1, k, j] = math.log(th["species"][k]["T_tr"])
    ltv = [CubicSpline(grid, lt[0, k]) for k in range(n)]
    T0 = [s["T_tr"] for s in sp]

    def Tk(k, t):
        return math.exp(sol.sol(t)[k])

    def tau_red(k, t):  # reduced time, d tau / dt = sqrt(T_k(t) / T_k(0))
        return quad(lambda s: math.sqrt(Tk(k, s) / T0[k]), 0, t, epsabs=0, epsrel=1e-12,
                    limit=400)[0] if t > 0 else 0.0

    # reduced times on a fine grid (spline) for the kernel
    fine = np.concatenate(([0.0], np.geomspace(1e-4 * t_end, t_end, 200)))
    red = [CubicSpline(fine, [tau_red(k, t) for t in fine]) for k in range(n)]
    out = {"tau_v": [], "D": [], "msd": []}
    for k in range(n):
        m = sp[k]["mass"]

        def tv(t, k=k):
            return math.exp(ltv[k](t))

        tvs = [paper_at(t)[0]["species"][k]["tau_v"] for t in times]
        out["tau_v"].append([spl[0][k](t) * x for t, x in zip(times, tvs, strict=True)])
        out["D"].append([spl[0][k](t) * Tk(k, t) * x / m for t, x in zip(times, tvs, strict=True)])
        msd = []
        for t in times:
            tot = 0.0
            for part, w in ((1, 1.0 / 3.0), (2, 2.0 / 3.0)):
                f = spl[part][k]

                def integrand(t1):
                    D = f(t1) * Tk(k, t1) * tv(t1) / m
                    that = f(t1) * tv(t1) * math.sqrt(Tk(k, t1) / T0[k])
                    return D * -math.expm1(-(red[k](t) - red[k](t1)) / that)

                tot += w * 6 * quad(integrand, 0, t, epsabs=0, epsrel=1e-10, limit=400)[0]
            msd.append(tot)
        out["msd"].append(msd)
    return out


def sp_(name, m, s, n, **kw):
    d = {"name": name, "mass": m, "diameter": s, "density": n}
    d.update(kw)
    return d


TIMES = [0.5, 5.0, 50.0, 300.0]
CASES = {
    "binary far from the HCS": {
        "species": [sp_("a", 1, 1, 0.01, T_tr=1, T_rot=5), sp_("b", 4, 1.5, 0.005, T_tr=10, T_rot=0.1)],
        "restitution": {"normal": 0.8, "tangential": 0.3}},
    "rough tracer, per-pair values": {
        "species": [sp_("gas", 1, 1, 0.02, T_tr=1, T_rot=0.2), sp_("tr", 10, 2, 0, T_tr=30, T_rot=80)],
        "restitution": {"normal": 0.9, "tangential": 0.5,
                        "pairs": [{"species": ["gas", "tr"], "normal": 0.8, "tangential": 0.7}]}},
}

for name, base in CASES.items():
    req = dict(base, start="given", times=TIMES)
    rc, out = run("msd", dict(req, model="extended"))
    rcd, outd = run("diffusion", dict(req, model="extended"))
    rcp, outp = run("msd", req)
    if rc or rcd or rcp:
        check("%s: granmix answers" % name, False, (out + outd)[:300])
        continue
    ex, exd, pa = json.loads(out), json.loads(outd), json.loads(outp)
    check("%s: meta.model names the extended model" % name, ex["meta"]["model"]["name"] == "extended")
    want = independent(req, TIMES)
    worst = {"tau_v": 0.0, "D": 0.0, "msd": 0.0}
    for k, s in enumerate(ex["species"]):
        for j in range(len(TIMES)):
            worst["msd"] = max(worst["msd"], abs(s["msd"][j] / want["msd"][k][j] - 1))
            sd = exd["species"][k]
            worst["tau_v"] = max(worst["tau_v"], abs(sd["tau_v_series"][j] / want["tau_v"][k][j] - 1))
            worst["D"] = max(worst["D"], abs(sd["D_series"][j] / want["D"][k][j] - 1))
    for q in ("tau_v", "D", "msd"):
        check("%s: %s series as the independent integration (worst %.1e)" % (name, q, worst[q]),
              worst[q] < 2e-6, "%.3g" % worst[q])
    diff = max(abs(a["msd"][-1] / b["msd"][-1] - 1) for a, b in zip(ex["species"], pa["species"], strict=True))
    check("%s: the extended MSD differs from the paper's (%.1f %%)" % (name, 100 * diff), diff > 1e-3)

# started at the HCS: the HCS answer.  The given path's temperature ODE is
# the paper's, so its fixed point is the paper's HCS; the mixture is one
# whose extended HCS keeps the paper's temperatures (the cumulant theory has
# no solution at beta = -0.3).  Where the non-Maxwellian HCS moves them, the
# given path relaxes to the paper's HCS instead (docs/theory.md 2d, 6).
hreq = {"species": [sp_("a", 1, 1, 0.01), sp_("b", 4, 1.5, 0.005)],
        "restitution": {"normal": 0.8, "tangential": -0.3}, "model": "extended", "times": TIMES}
_, h = run("msd", hreq)
h = json.loads(h)
g = json.loads(json.dumps(hreq))
g["start"] = "given"
for k, s in enumerate(g["species"]):
    s["T_tr"], s["T_rot"] = h["species"][k]["T_tr"], h["species"][k]["T_rot"]
_, gout = run("msd", g)
gd = json.loads(gout)
worst = max(abs(a["msd"][j] / b["msd"][j] - 1) for a, b in zip(gd["species"], h["species"], strict=True)
            for j in range(len(TIMES)))
check("started at the HCS, the given path gives the HCS answer (worst %.1e)" % worst, worst < 1e-9,
      "%.3g" % worst)

TALLY.finish()
