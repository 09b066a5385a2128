#!/usr/bin/env python3
"""The extended model's non-Maxwellian HCS (docs/theory.md, section 6)
through the command line, against an independent re-implementation of its
collision integrals (numpy here; core/cumulants.c in the service).

The re-implementation follows the collision rule as the simulation states
it (core/dsmc.h: g = v1 - v2 - e x (u1 + u2), D = alpha g_n + eta g_t,
v1' = v1 - D/m_k, u1' = u1 - e x D/(q_k m_k), u = sigma/2 w) with e = z, and
averages over Maxwellians by other rules than the C code: 8-point
Gauss-Hermite in every Gaussian variable (the C code: 7), all three
component groups (x, y, z) computed separately (the C code uses the
symmetry x ~ y), the kernel Theta(g) g by an 8-point Gauss rule for the
weight t e^{-t^2/2} on [0, inf) built here from its moments (mpmath, 50
digits), and the moments of the sums of the groups by explicit multinomial
convolution, for the monomials the balances need only.

Checks, at the temperatures and cumulants the service returns, of the
non-linear theory (docs/theory.md 6.7: the productions keep the products
of one cumulant of each partner, and the fourth-moment balances keep
a x J whole): every species cools at the answer's one rate (temperature
balances), and the fourth-moment balances hold (residuals / xi below
1e-8); out of range, the paper's temperatures with a warning; the smooth
one-component a20 solves its quadratic equation; "model": "paper" is unchanged (its
numbers against those of the build before the cumulant theory, stored in
tests/extended/paper_numbers.json).  Ends with "N passed, M failed"."""
import itertools
import json
import re
import math
import os
import sys

import mpmath
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from extended_ref import closure_components, closure_family  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))
from tally import Tally, granmix  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
BIN = os.path.join(sys.argv[1] if len(sys.argv) > 1 else "bin", "granmix")
TALLY = Tally()
check = TALLY.check


def run(endpoint, req):
    # a kinetic iterate costs about a second per species, more on a loaded
    # machine: its requests get a budget past the command's default 10 s
    budget = ["--compute-seconds", "120"] if req.get("kinetic_iterate") in (
        "finite_tails", "always") else []
    return granmix(BIN, budget + [endpoint], req)


def half_rule(n):
    """Gauss nodes and weights for t e^{-t^2/2} dt / sqrt(2 pi) on [0, inf)
    (Golub-Welsch from the moments, in 50 digits)."""
    mpmath.mp.dps = 50
    mom = [mpmath.mpf(2) ** (mpmath.mpf(j) / 2) * mpmath.gamma(mpmath.mpf(j) / 2 + 1)
           for j in range(2 * n + 1)]
    H = mpmath.matrix(n + 1, n + 1)
    for a in range(n + 1):
        for b in range(n + 1):
            H[a, b] = mom[a + b]
    R = mpmath.cholesky(H).T
    alpha = [R[j, j + 1] / R[j, j] - (R[j - 1, j] / R[j - 1, j - 1] if j > 0 else 0)
             for j in range(n)]
    beta = [R[j + 1, j + 1] / R[j, j] for j in range(n - 1)]
    J = mpmath.matrix(n, n)
    for j in range(n):
        J[j, j] = alpha[j]
        if j + 1 < n:
            J[j, j + 1] = J[j + 1, j] = beta[j]
    E, Q = mpmath.eigsy(J)
    x = np.array([float(E[j]) for j in range(n)])
    w = np.array([float(mom[0] * Q[0, j] ** 2) for j in range(n)]) / math.sqrt(2 * math.pi)
    return x, w


GX, GW = np.polynomial.hermite_e.hermegauss(8)
GW = GW / GW.sum()
TX, TW = half_rule(8)


def mixture(req):
    sp = req["species"]
    n = len(sp)
    rest = req["restitution"]
    m = [s["mass"] for s in sp]
    sig = [s["diameter"] for s in sp]
    dens = [s["density"] for s in sp]
    q = [s.get("inertia", 0.4) for s in sp]
    eps, beta = rest["normal"], rest["tangential"]
    phi = math.pi / 6 * sum(d * s ** 3 for d, s in zip(dens, sig, strict=True))
    s2 = sum(d * s ** 2 for d, s in zip(dens, sig, strict=True))
    return n, m, sig, dens, q, eps, beta, phi, s2


def group_moments(nodes, weights, Qfun, down=None):
    """E[prod Q_j^n_j] over the nodes for every n in down (DOWN)."""
    Q = Qfun(nodes)  # (6, N)
    out = {}
    for n in DOWN if down is None else down:
        out[n] = float(np.sum(weights * np.prod([Q[j] ** n[j] for j in range(6)], axis=0)))
    return out


def grid(*axes):
    pts = np.meshgrid(*[a[0] for a in axes], indexing="ij")
    wts = np.meshgrid(*[a[1] for a in axes], indexing="ij")
    return [p.reshape(-1) for p in pts], np.prod([w.reshape(-1) for w in wts], axis=0)


def pair_moments(req, ans, k, i, temps=None, needed=None, down=None):
    """n_i sigma^2 g2 int de <Theta(g.e)(g.e) Q^n> for every n: the six
    quadratic forms (x1, y1, x2, y2, x1', y1').  temps: (T_tr, T_rot) of
    particle 1 and of particle 2 instead of the answer's (Maxwellians at
    any temperatures, e.g. two components of a mixture of Maxwellians);
    needed, down: the exponents wanted (NEEDED, DOWN by default)."""
    needed = NEEDED if needed is None else needed
    n, m, sig, dens, q, eps, beta, phi, s2 = mixture(req)
    sp = ans["species"]
    mki = m[k] * m[i] / (m[k] + m[i])
    qki = 0.0 if q[k] == 0 or q[i] == 0 else q[k] * q[i] * (m[k] + m[i]) / (q[k] * m[k] + q[i] * m[i])
    alpha = mki * (1 + eps)
    eta = mki * qki * (1 + beta) / (1 + qki)
    ski = (sig[k] + sig[i]) / 2
    g2 = 1 / (1 - phi) + sig[k] * sig[i] * math.pi * s2 / (4 * ski * (1 - phi) ** 2)
    pre = dens[i] * ski ** 2 * g2 * 4 * math.pi
    Tk, Rk, Ti, Ri = temps if temps is not None else (
        sp[k]["T_tr"], sp[k]["T_rot"], sp[i]["T_tr"], sp[i]["T_rot"])
    thk, thi = Tk / m[k], Ti / m[i]
    rk = Rk is not None and q[k] > 0
    ri = Ri is not None and q[i] > 0
    sk = Rk / (q[k] * m[k]) if rk else 0.0
    si = Ri / (q[i] * m[i]) if ri else 0.0
    a, b = alpha / m[k], eta / m[k]
    c = eta / (q[k] * m[k]) if rk else 0.0

    def sq(x, var):
        return x * x / (2 * var) if var > 0 else 0 * x

    def tangential(sign):
        # x group: (v1x, v2x, u1y, u2y), G_x = g_x + U_y;  y group:
        # (v1y, v2y, u1x, u2x), G_y = g_y - U_x; u1' = u1 - e x D / (q m)
        def Q(p):
            v1, v2 = math.sqrt(thk) * p[0], math.sqrt(thi) * p[1]
            u1, u2 = math.sqrt(sk) * p[2], math.sqrt(si) * p[3]
            G = v1 - v2 + sign * (u1 + u2)
            D = eta * G
            v1p = v1 - D / m[k]
            u1p = u1 - sign * (c * G)  # e x D along this spin component
            return np.array([sq(v1, thk), sq(u1, sk), sq(v2, thi), sq(u2, si),
                             sq(v1p, thk), sq(u1p, sk)])
        return Q

    def normal(p):
        S = thk + thi
        g = math.sqrt(S) * p[0]
        H = math.sqrt(thk * thi / S) * p[1]
        v1, v2 = H + thk / S * g, H - thi / S * g
        u1, u2 = math.sqrt(sk) * p[2], math.sqrt(si) * p[3]
        v1p = v1 - a * g
        return np.array([sq(v1, thk), sq(u1, sk), sq(v2, thi), sq(u2, si), sq(v1p, thk), sq(u1, sk)])

    g = (GX, GW)
    pts, wts = grid(g, g, g, g)
    Mx = group_moments(pts, wts, tangential(+1.0), down)
    My = group_moments(pts, wts, tangential(-1.0), down)
    ptz, wtz = grid((TX, TW), g, g, g)
    Mz = group_moments(ptz, wtz * math.sqrt(thk + thi), normal, down)
    _ = b
    M = {}
    for nn in needed:
        tot = 0.0
        for na in itertools.product(*[range(x + 1) for x in nn]):
            rest = tuple(x - y for x, y in zip(nn, na, strict=True))
            for nb in itertools.product(*[range(x + 1) for x in rest]):
                nc = tuple(x - y for x, y in zip(rest, nb, strict=True))
                coef = 1.0
                for j in range(6):
                    coef *= math.comb(nn[j], na[j]) * math.comb(nn[j] - na[j], nb[j])
                tot += coef * Mx[na] * My[nb] * Mz[nc]
        M[nn] = pre * tot
    return M, rk, ri


def poly_expect(M, poly):
    """poly: {exponent tuple: coefficient}."""
    return sum(cf * M[e] for e, cf in poly.items())


def pmul(p, r):
    out = {}
    for e1, c1 in p.items():
        for e2, c2 in r.items():
            e = tuple(x + y for x, y in zip(e1, e2, strict=True))
            out[e] = out.get(e, 0.0) + c1 * c2
    return out


def mono(**kw):
    idx = {"x1": 0, "y1": 1, "x2": 2, "y2": 3, "x1p": 4, "y1p": 5}
    e = [0] * 6
    for k, v in kw.items():
        e[idx[k]] = v
    return tuple(e)


def S2(var):
    return {mono(): 15 / 8, mono(**{var: 1}): -2.5, mono(**{var: 2}): 0.5}


def S1S1(xv, yv):
    return {mono(): 9 / 4, mono(**{xv: 1}): -1.5, mono(**{yv: 1}): -1.5, mono(**{xv: 1, yv: 1}): 1.0}


PSI = {
    "x": {mono(x1p=1): 1.0, mono(x1=1): -1.0},
    "y": {mono(y1p=1): 1.0, mono(y1=1): -1.0},
    "xx": {mono(x1p=2): 1.0, mono(x1=2): -1.0},
    "yy": {mono(y1p=2): 1.0, mono(y1=2): -1.0},
    "xy": {mono(x1p=1, y1p=1): 1.0, mono(x1=1, y1=1): -1.0},
}
ONE = {mono(): 1.0}
W1 = [S2("x1"), S2("y1"), S1S1("x1", "y1")]
W2 = [S2("x2"), S2("y2"), S1S1("x2", "y2")]
# every weight: 1, one cumulant of either particle, one of each
WEIGHTS = [ONE] + W1 + W2 + [pmul(a, b) for a in W1 for b in W2]
NEEDED = sorted({e for w in WEIGHTS for psi in PSI.values() for e in pmul(w, psi)})
DOWN = sorted({d for e in NEEDED for d in itertools.product(*[range(x + 1) for x in e])})


def residuals(req, ans):
    """Largest |balance residual| / xi over the species and equations."""
    n = len(req["species"])
    sp = ans["species"]
    cum = [s["cumulants"] for s in sp]
    xi = ans["cooling_rate"]
    worst = 0.0
    for k in range(n):
        J = dict.fromkeys(PSI, 0.0)
        J0 = dict.fromkeys(PSI, 0.0)
        for i in range(n):
            M, rk, ri = pair_moments(req, ans, k, i)
            ak = [cum[k]["a20"]] + ([cum[k]["a02"], cum[k]["a11"]] if rk else [0.0, 0.0])
            ai = [cum[i]["a20"]] + ([cum[i]["a02"], cum[i]["a11"]] if ri else [0.0, 0.0])
            wts = [(ONE, 1.0)] + [(W1[q], ak[q]) for q in range(3)] + [(W2[q], ai[q]) for q in range(3)]
            wts += [(pmul(W1[q], W2[r]), ak[q] * ai[r]) for q in range(3) for r in range(3)]
            for name, psi in PSI.items():
                if name in ("y", "yy", "xy") and not rk:
                    continue
                for w, a in wts:
                    if a != 0.0:
                        J[name] += a * poly_expect(M, pmul(w, psi))
        rk = sp[k]["T_rot"] is not None
        res = [-2 / 3 * J["x"] - xi,
               J["xx"] - 5 * (1 + cum[k]["a20"]) * J["x"]]
        if rk:
            res += [-2 / 3 * J["y"] - xi,
                    J["yy"] - 5 * (1 + cum[k]["a02"]) * J["y"],
                    J["xy"] - 1.5 * (1 + cum[k]["a11"]) * (J["x"] + J["y"])]
        worst = max(worst, max(abs(r) / xi for r in res))
    return worst


# the mixture of Maxwellians (docs/theory.md 6.9): only the Maxwellian
# productions of the five moments are needed, at every pair of components
C_NEEDED = sorted({e for psi in PSI.values() for e in psi})
C_DOWN = sorted({d for e in C_NEEDED for d in itertools.product(*[range(x + 1) for x in e])})


def closure_residuals(req, ans):
    """Largest |balance residual| / (xi <psi>) of a mixture-of-Maxwellians
    answer: for every species the productions of <E>, <E_w>, <E^2>, <E_w^2>
    and <E E_w> (E = m v^2/2, E_w = I w^2/2), summed over every pair of
    components of it and of each partner, against -d xi <psi> (d: the
    degree in the energies), the moments of the mixture itself."""
    n = len(req["species"])
    sp_ = ans["species"]
    xi = ans["cooling_rate"]
    rot = [s["T_rot"] is not None and req["species"][k].get("inertia", 0.4) > 0
           for k, s in enumerate(sp_)]
    comps = [closure_components(s, closure_family(ans)) for s in sp_]
    worst = 0.0
    for k in range(n):
        G = dict.fromkeys(PSI, 0.0)
        for i in range(n):
            for wc, tc, rc in comps[k]:
                for wd, td, rd in comps[i]:
                    M, _, _ = pair_moments(req, ans, k, i, (tc, rc, td, rd), C_NEEDED, C_DOWN)
                    scale = {"x": tc, "xx": tc * tc}
                    if rot[k]:
                        scale.update(y=rc, yy=rc * rc, xy=tc * rc)
                    for name, f in scale.items():
                        G[name] += wc * wd * f * poly_expect(M, PSI[name])
        mom = {"x": sum(w * 1.5 * t for w, t, _ in comps[k]),
               "xx": sum(w * 3.75 * t * t for w, t, _ in comps[k])}
        if rot[k]:
            mom.update(y=sum(w * 1.5 * r for w, _, r in comps[k]),
                       yy=sum(w * 3.75 * r * r for w, _, r in comps[k]),
                       xy=sum(w * 2.25 * t * r for w, t, r in comps[k]))
        for name, v in mom.items():
            d = 1 if name in ("x", "y") else 2
            worst = max(worst, abs(G[name] + d * xi * v) / (xi * v))
    return worst


def closure_served(ans):
    return any(s["groups"].get("mixture_of_maxwellians") == 1 for s in ans["meta"]["model"]["species"])


def sp(name, m, s, n, **kw):
    d = {"name": name, "mass": m, "diameter": s, "density": n}
    d.update(kw)
    return d


CASES = {
    "one species eps 0.9 beta 0.5": {"species": [sp("g", 1, 1, 0.01)],
                                     "restitution": {"normal": 0.9, "tangential": 0.5}},
    "Fig. 2 at beta 0.9 (ternary, mass ratio 500)": {
        "species": [sp("m1", 1, 1, 0.001), sp("m100", 100, 100 ** (1 / 3), 0.001),
                    sp("m500", 500, 500 ** (1 / 3), 0.001)],
        "restitution": {"normal": 0.5, "tangential": 0.9}},
    "binary with a q = 0 species": {"species": [sp("a", 1, 1, 0.01), sp("b", 5, 1.5, 0.005, inertia=0)],
                                    "restitution": {"normal": 0.8, "tangential": 0.5}},
    "one species eps 0.5 beta 0.5 (a02 = 0.32)": {"species": [sp("g", 1, 1, 0.01)],
                                                  "restitution": {"normal": 0.5, "tangential": 0.5}},
    "Fig. 2 at beta -0.5 (the coupled family: no log-normal root)": {
        "species": [sp("m1", 1, 1, 0.001), sp("m100", 100, 100 ** (1 / 3), 0.001),
                    sp("m500", 500, 500 ** (1 / 3), 0.001)],
        "restitution": {"normal": 0.5, "tangential": -0.5}},
    "one species eps 0.7 beta -0.5 (the coupled family)": {"species": [sp("g", 1, 1, 0.01)],
                                                           "restitution": {"normal": 0.7, "tangential": -0.5}},
    "Fig. 1 (the cumulant theory's branch folds)": {
        "species": [sp("m1", 1, 1, 0.001), sp("m100", 100, 100 ** (1 / 3), 0.001),
                    sp("m500", 500, 500 ** (1 / 3), 0.001)],
        "restitution": {"normal": 0.5, "tangential": 0.5}},
}

# Where the mixture of Maxwellians has a root it is the extended HCS
# (docs/theory.md 6.9), the cumulant theory elsewhere: each answer is
# checked against the balances of the state it says it is (its groups).
paths, families = set(), set()
for name, req in CASES.items():
    rc, out = run("temperatures", dict(req, model="extended", kinetic_iterate="never"))
    ans = json.loads(out)
    ok = rc == 0 and all("cumulants" in s for s in ans.get("species", []))
    check("%s: the extended answer carries its cumulants" % name, ok)
    if not ok:
        continue
    served = closure_served(ans)
    paths.add(served)
    family = ans["meta"]["hcs"].get("closure")
    families.add(family)
    check("%s: meta.hcs.closure (%s) says what the groups say" % (name, family),
          (family in ("lognormal_mixture", "coupled_mixture")) == served and
          family in ("lognormal_mixture", "coupled_mixture", "cumulants", "maxwellian"))
    if served:
        check("%s: \"never\" gives the closure's temperatures, no kinetic iterate" % name,
              "temperatures" not in ans["meta"]["hcs"] and
              not any("the temperatures are one kinetic iterate" in x
                      for x in ans["meta"]["warnings"]))
        w = closure_residuals(req, ans)
        check("%s: the answer solves the mixture of Maxwellians' balances of <E>, <E_w>, <E^2>, "
              "<E_w^2>, <E E_w> (worst %.1e)" % (name, w), w < 1e-8, "%.3g" % w)
    else:
        w = residuals(req, ans)
        check("%s: the answer solves the balances of the second and fourth moments (worst %.1e)"
              % (name, w), w < 1e-8, "%.3g" % w)
    rc, out = run("temperatures", req)
    pa = json.loads(out)
    moved = any(abs(a["T_tr"] / b["T_tr"] - 1) > 1e-4 for a, b in
                zip(pa["species"][1:], ans["species"][1:], strict=True)) or any(
        a["T_rot"] is not None and abs(a["T_rot"] / b["T_rot"] - 1) > 1e-4
        for a, b in zip(pa["species"], ans["species"], strict=True))
    check("%s: the non-Maxwellian temperatures differ from the paper's" % name, moved)

# meta.model's hcs_correction group of the extended answer: how far its HCS
# moved from the paper's, recomputed here from the two answers' numbers
for name, req in CASES.items():
    _, a = run("temperatures", req)
    _, b = run("temperatures", dict(req, model="extended"))
    pa, ex = json.loads(a), json.loads(b)
    dz = abs(math.log(ex["cooling_rate"] / pa["cooling_rate"]))
    worst, names_ok = 0.0, True
    for k, (p, e) in enumerate(zip(pa["species"], ex["species"], strict=True)):
        d = max(dz, abs(math.log(e["T_tr"] / ex["species"][0]["T_tr"]) -
                        math.log(p["T_tr"] / pa["species"][0]["T_tr"])))
        if e["T_rot"] is not None:
            d = max(d, abs(math.log(e["T_rot"] / e["T_tr"]) - math.log(p["T_rot"] / p["T_tr"])))
        got = ex["meta"]["model"]["species"][k]["groups"]["hcs_correction"]
        worst = max(worst, abs(got - math.log(1e-3 + d)))
        names_ok = names_ok and "hcs_correction" not in pa["meta"]["model"]["species"][k]["groups"]
    check("%s: the extended estimate's hcs_correction is ln(0.001 + the HCS's move from the paper's) "
          "(worst %.1e), and the paper's estimate has no such group" % (name, worst),
          worst < 1e-12 and names_ok, "%.3g" % worst)

check("the cases reach both families of the mixture of Maxwellians (%s)" % sorted(f for f in families if f),
      {"lognormal_mixture", "coupled_mixture"} <= families)
check("the cases reach both states (the mixture of Maxwellians, the cumulant theory)",
      paths == {True, False}, str(paths))

# the default, light_species (docs/theory.md 6.13): the iterate for exactly
# the species with 3/4 of their collision rate with partners 10 times
# heavier (recomputed here from the closure's temperatures and the pair
# frequencies n_i sigma_ki^2 chi_ki sqrt(T_k/m_k + T_i/m_i)), the same solve
# as "always" gives that species, and the closure's temperatures for the
# others, in the closure's scale (their ratios and T_rot/T_tr unchanged)


def light_among_heavies(req, closure):
    spc, T = req["species"], [x["T_tr"] for x in closure["species"]]
    phi = closure["meta"]["packing_fraction"]
    sum2 = sum(c["density"] * c["diameter"] ** 2 for c in spc)
    out = []
    for k, a in enumerate(spc):
        rate = {}
        for i, b in enumerate(spc):
            if b["density"] <= 0:
                continue
            s = (a["diameter"] + b["diameter"]) / 2
            # the served contact value (Percus-Yevick's, "pair_correlation"
            # "py"): 1/(1-phi) + (pi/4) sigma_k sigma_i sum_j n_j sigma_j^2
            # / (sigma_ki (1-phi)^2)
            chi = 1 / (1 - phi) + math.pi / 4 * a["diameter"] * b["diameter"] * sum2 / (
                s * (1 - phi) ** 2)
            rate[i] = b["density"] * s * s * chi * math.sqrt(T[k] / a["mass"] + T[i] / b["mass"])
        heavy = sum(v for i, v in rate.items() if spc[i]["mass"] >= 10 * a["mass"])
        if a["density"] > 0 and heavy >= 0.75 * sum(rate.values()):
            out.append(a["name"])
    return out


def edge(heavy_mass, heavy_density):
    return {"species": [sp("light", 1, 1, 0.01), sp("heavy", heavy_mass, 2, heavy_density)],
            "restitution": {"normal": 0.5, "tangential": 0.5}}


# the rule's edges: 73 % of the light species' collisions with the heavy
# one (not picked), 76 % (picked), and 80 % with a partner 9.9 times
# heavier (not picked) or 10 times (picked)
LIGHT_EDGES = {"binary, 73 % of collisions with a partner 20 times heavier": edge(20, 0.015),
               "binary, 76 % of collisions with a partner 20 times heavier": edge(20, 0.018),
               "binary, 80 % of collisions with a partner 9.9 times heavier": edge(9.9, 0.025),
               "binary, 80 % of collisions with a partner 10 times heavier": edge(10, 0.025)}
for name, req in list(CASES.items()) + list(LIGHT_EDGES.items()):
    _, a = run("temperatures", dict(req, model="extended", kinetic_iterate="never"))
    rc, b = run("temperatures", dict(req, model="extended"))
    closure, dflt = json.loads(a), json.loads(b)
    if closure["meta"]["hcs"].get("closure") not in ("lognormal_mixture", "coupled_mixture"):
        check("%s: the default iterates nothing off a mixture state" % name,
              rc == 0 and "temperatures" not in dflt["meta"]["hcs"] and
              dflt["species"] == closure["species"])
        continue
    want = light_among_heavies(req, closure)
    got = dflt["meta"]["hcs"].get("iterated_species", [])
    check("%s: the default iterates the light species among heavies, %s (got %s)"
          % (name, want, got), rc == 0 and got == want and
          (dflt["meta"]["hcs"].get("temperatures") == "kinetic_iterate") == bool(want))
    if not want:
        continue
    _, c = run("temperatures", dict(req, model="extended", kinetic_iterate="always"))
    always = json.loads(c)
    idx = [k for k, x in enumerate(req["species"]) if x["name"] in want]
    rest = [k for k in range(len(req["species"])) if k not in idx]

    def rot(ans, k):
        x = ans["species"][k]
        return x["T_rot"] / x["T_tr"] if x["T_rot"] is not None else None
    same_solve = all(rot(dflt, k) == rot(always, k) for k in idx) and all(
        abs(rot(dflt, k) / rot(closure, k) - 1) > 1e-4 for k in idx if rot(dflt, k) is not None)
    kept = all(rot(dflt, k) is None or abs(rot(dflt, k) / rot(closure, k) - 1) < 1e-12
               for k in rest) and all(
        abs(dflt["species"][i]["T_tr"] / dflt["species"][j]["T_tr"] /
            (closure["species"][i]["T_tr"] / closure["species"][j]["T_tr"]) - 1) < 1e-12
        for i in rest for j in rest)
    warned = [x for x in dflt["meta"]["warnings"] if "one kinetic iterate" in x]
    check("%s: the light species' T_rot/T_tr is always's solve, the others keep the closure's "
          "ratios, the first species its T_tr, and one warning names exactly the iterated"
          % name, same_solve and kept and
          dflt["species"][0]["T_tr"] == closure["species"][0]["T_tr"] and len(warned) == 1 and
          all((("\"%s\" T_tr" % x["name"]) in warned[0]) == (x["name"] in want)
              for x in req["species"]))
    check("%s: the cooling rate and the cumulants stay the closure's" % name,
          dflt["cooling_rate"] == closure["cooling_rate"] and all(
              x.get("cumulants") == y.get("cumulants")
              for x, y in zip(closure["species"], dflt["species"], strict=True)))

# the kinetic iterate on request (docs/theory.md 6.12): it keeps the
# closure's cooling rate and cumulants and moves its temperatures, says so
# with its errors, and is declined with a reason where its mode excludes the
# state; any other value than "never" needs the extended model in the HCS
ITERATE = {
    "Fig. 1, finite_tails (every spin tail's fourth moment finite)":
        (CASES["Fig. 1 (the cumulant theory's branch folds)"], "finite_tails", ["m1", "m100", "m500"]),
    "Fig. 2 at beta -0.5, finite_tails (a tail past the pole: the light-species rule)":
        (CASES["Fig. 2 at beta -0.5 (the coupled family: no log-normal root)"], "finite_tails",
         ["m1"]),
    "one species, coupled family, finite_tails (a tail past the pole, no light species)":
        (CASES["one species eps 0.7 beta -0.5 (the coupled family)"], "finite_tails", []),
    "Fig. 2 at beta -0.5, always":
        (CASES["Fig. 2 at beta -0.5 (the coupled family: no log-normal root)"], "always",
         ["m1", "m100", "m500"]),
    "smooth binary, always (no mixture state)":
        ({"species": [sp("a", 1, 1, 0.01), sp("b", 4, 1.5, 0.005)],
          "restitution": {"normal": 0.8, "tangential": -1}}, "always", []),
}
for name, (req, mode, iterated) in ITERATE.items():
    applied = bool(iterated)
    _, a = run("temperatures", dict(req, model="extended", kinetic_iterate="never"))
    rc, b = run("temperatures", dict(req, model="extended", kinetic_iterate=mode))
    closure, it = json.loads(a), json.loads(b)
    says = it["meta"]["hcs"].get("temperatures") == "kinetic_iterate"
    if not applied:
        declined = any(("\"kinetic_iterate\": \"%s\" is not applied here" % mode) in x
                       for x in it["meta"]["warnings"])
        check("%s: not applied, the closure's answer, and a warning says why" % name,
              rc == 0 and not says and declined and it["species"] == closure["species"])
        continue
    same = it["cooling_rate"] == closure["cooling_rate"] and all(
        x.get("cumulants") == y.get("cumulants")
        for x, y in zip(closure["species"], it["species"], strict=True))
    moved = max(abs(x["T_rot"] / x["T_tr"] / (y["T_rot"] / y["T_tr"]) - 1) for x, y in
                zip(closure["species"], it["species"], strict=True) if x["T_rot"] is not None)
    warned = [x for x in it["meta"]["warnings"] if "one kinetic iterate" in x]
    errors_named = bool(warned) and all((("\"%s\" T_tr" % x["name"]) in warned[0]) ==
                                        (x["name"] in iterated) for x in it["species"])
    check("%s: keeps the closure's cooling rate and cumulants, moves the temperatures "
          "(T_rot/T_tr by up to %.1f %%), meta.hcs and a warning with the iterated species' "
          "errors say so" % (name, 100 * moved),
          rc == 0 and says and same and moved > 1e-3 and errors_named and
          it["meta"]["hcs"].get("iterated_species") == iterated and
          it["species"][0]["T_tr"] == closure["species"][0]["T_tr"] and
          it["meta"]["error_estimate"] > 1e-3)
    rc2, b2 = run("temperatures", dict(req, model="extended", kinetic_iterate=mode))
    check("%s: the same request gives the same bytes (a seeded solve)" % name, b2 == b)
for body, what in (
        (dict(CASES["one species eps 0.9 beta 0.5"], kinetic_iterate="always"), "the paper's model"),
        (dict(CASES["one species eps 0.9 beta 0.5"], model="extended", kinetic_iterate="sometimes"),
         "an unknown value")):
    rc, out = run("temperatures", body)
    err = json.loads(out)
    pointers = [e.get("pointer") for e in err.get("errors", [])]
    check("kinetic_iterate with %s is refused at /kinetic_iterate" % what,
          rc != 0 and "/kinetic_iterate" in pointers, out[:200])
# light_species, the default, is a rule: named with the paper's model it
# changes nothing (the bytes of the request without it)
_, a = run("temperatures", CASES["Fig. 2 at beta -0.5 (the coupled family: no log-normal root)"])
rc, b = run("temperatures", dict(CASES["Fig. 2 at beta -0.5 (the coupled family: no log-normal root)"],
                                 kinetic_iterate="light_species"))
check("\"light_species\" with the paper's model is accepted and gives the paper's bytes",
      rc == 0 and a == b)

# out of both theories' range: the paper's temperatures, a warning, no cumulants
OUT = {
    "nearly smooth, beta -0.9 (no solution)": {"species": [sp("g", 1, 1, 0.01)],
                                               "restitution": {"normal": 0.9, "tangential": -0.9}},
}
TRACER = {"species": [sp("gas", 1, 1, 0.01), sp("tr", 100, 2, 0)],
          "restitution": {"normal": 0.9, "tangential": 0.5}}
for name, req in OUT.items():
    _, a = run("temperatures", req)
    rc, b = run("temperatures", dict(req, model="extended"))
    pa, ex = json.loads(a), json.loads(b)
    same = all(x[f] == y[f] for x, y in zip(pa["species"], ex["species"], strict=True)
               for f in ("T_tr", "T_rot", "cooling_rate_tr"))
    warned = any("accuracy degraded" in w and "paper's" in w for w in ex["meta"]["warnings"])
    check("%s: the paper's temperatures, a warning, no cumulants" % name,
          rc == 0 and same and warned and all("cumulants" not in x for x in ex["species"]))
    moved = [s["groups"]["hcs_correction"] for s in ex["meta"]["model"]["species"]]
    check("%s: hcs_correction says the HCS did not move (ln 0.001)" % name,
          all(v == math.log(1e-3) for v in moved), str(moved))

# the warnings name a species as the response does (by its name, never by a
# position that could be read as another species' name or index)
_, b = run("temperatures", dict(TRACER, model="extended"))
tr = json.loads(b)
named = [w for w in tr["meta"]["warnings"] if "species" in w]
check("heavy rough tracer: every species warning names it 'species \"tr\"'",
      len(named) >= 2 and all('species "tr"' in w for w in named) and
      not any(re.search(r"species [0-9]", w) for w in named), str(named))
# the hosts are solved by themselves (a tracer does not act on them): the
# gas's answer is the one-species answer, to the last bit
_, g = run("temperatures", {"species": [TRACER["species"][0]], "restitution": TRACER["restitution"],
                            "model": "extended"})
gas = json.loads(g)
check("heavy rough tracer: the gas's extended HCS is the gas's alone, bit for bit",
      all(tr["species"][0][f] == gas["species"][0][f] for f in ("T_tr", "T_rot", "cooling_rate_tr"))
      and tr["species"][0]["cumulants"] == gas["species"][0]["cumulants"]
      and tr["meta"]["hcs"]["closure"] == gas["meta"]["hcs"]["closure"], str(tr["species"][0]))

# one component of smooth spheres: the balance of <c^4> is a quadratic in a2
# whose coefficients are the integrals above; its root nearest 0 is the
# answer's, and it is the first-Sonine value up to O(a2^2)
smooth_paths = set()
for eps in (0.3, 0.6, 0.9):
    req = {"species": [sp("g", 1, 1, 0.01)], "restitution": {"normal": eps, "tangential": -1},
           "model": "extended"}
    rc, out = run("temperatures", req)
    ans = json.loads(out)
    if rc != 0 or "cumulants" not in ans["species"][0]:
        check("smooth one component, eps = %g: the answer carries a2" % eps, False, out[:200])
        continue
    a2 = ans["species"][0]["cumulants"]["a20"]
    lin = 16 * (1 - eps) * (1 - 2 * eps * eps) / (81 - 17 * eps + 30 * eps * eps * (1 - eps))
    if closure_served(ans):
        # a spread of temperatures: its two balances, and near the first
        # Sonine value (the simulation: 0.102 +- 0.003 at eps = 0.3,
        # docs/theory.md 6.9)
        w = closure_residuals(dict(req), ans)
        smooth_paths.add(True)
        check("smooth one component, eps = %g: a2 = %.10g from the mixture of Maxwellians, its "
              "balances hold (worst %.1e; first Sonine %.6g)" % (eps, a2, w, lin),
              w < 1e-8 and abs(a2 - lin) <= 4 * lin * lin + 1e-12)
        continue
    smooth_paths.add(False)
    M, _, _ = pair_moments(req, ans, 0, 0)
    jx = [poly_expect(M, pmul(w, PSI["x"])) for w in (ONE, pmul(W1[0], ONE), pmul(W1[0], W2[0]))]
    jxx = [poly_expect(M, pmul(w, PSI["xx"])) for w in (ONE, pmul(W1[0], ONE), pmul(W1[0], W2[0]))]
    jx2 = poly_expect(M, pmul(W2[0], PSI["x"]))
    jxx2 = poly_expect(M, pmul(W2[0], PSI["xx"]))
    # J(a) = c0 + c1 a + c2 a^2; F = Jxx(a) - 5 (1 + a) Jx(a) = 0
    c0, c1, c2 = jx[0], jx[1] + jx2, jx[2]
    d0, d1, d2 = jxx[0], jxx[1] + jxx2, jxx[2]
    poly = [-5 * c2, d2 - 5 * (c1 + c2), d1 - 5 * (c0 + c1), d0 - 5 * c0]
    roots = [r.real for r in np.roots(poly) if abs(r.imag) < 1e-12]
    want = min(roots, key=abs)
    check("smooth one component, eps = %g: a2 = %.10g, root of the cubic %.10g (first Sonine %.6g)"
          % (eps, a2, want, lin),
          abs(a2 - want) <= 1e-9 * abs(want) and abs(a2 - lin) <= 4 * lin * lin + 1e-12)

check("smooth one component: both states reached (eps 0.3, 0.6 the mixture of Maxwellians, "
      "0.9 the cumulant theory)", smooth_paths == {True, False}, str(smooth_paths))

# "model": "paper": the numbers of the build before the cumulant theory
golden = json.load(open(os.path.join(HERE, "paper_numbers.json")))
for name, entry in golden.items():
    rc, out = run(entry["endpoint"], entry["request"])
    got = json.loads(out)
    diff = []
    for k, s in enumerate(entry["species"]):
        for f, v in s.items():
            if got["species"][k][f] != v:
                diff.append("%s[%d] %r != %r" % (f, k, got["species"][k][f], v))
    for f in ("cooling_rate", "tau0"):
        if got[f] != entry[f]:
            diff.append(f)
    check("paper model unchanged: %s" % name, rc == 0 and not diff, "; ".join(diff[:3]))

TALLY.finish()
