#!/usr/bin/python3
"""The heavy rough tracer's HCS with its velocity anisotropic about its spin:
a diagnostic of a closure the served model does not have (docs/theory.md 6.10).

    python3 tools/tracer_anisotropic.py BIN_DIR [--samples N] [--seeds S1,S2,...]
                                        [--spin-dependent]

The tracer (m = 100, sigma = 2, q = 0.4, density 0) in a gas (m = 1,
sigma = 1, n = 0.01, q = 0.4) at eps = 0.9, beta = 0.5, the validation case
tracer100.  The simulation puts the tracer's velocity across its spin
(orientation b = -0.40): the spin kicks it sideways.  The ansatz here keeps
the spin Maxwellian at T_rot and makes the velocity, given the spin, a
Gaussian with temperature T_par along the spin's direction and T_perp across
it, f = M(w; T_rot) N(v; T_par w^ w^ + T_perp (1 - w^ w^)); then
T_tr = (T_par + 2 T_perp)/3 and b = (T_par - T_perp)/(T_par + 2 T_perp).
Its three energies E_par = m (v.w^)^2/2, E_perp = m |v|^2/2 - E_par and
E_w = I |w|^2/2 must decay at the host's cooling rate zeta in the HCS:
J[E] + zeta <E> = 0, with J the collisional production against the host
(a Maxwellian at the paper's HCS: the tracer does not act on it).  J is a
Monte-Carlo average of the collision rule (written here, numpy, as in
tools/tracer_check.py; nothing shared with core/) with common random
numbers, so that the balances are smooth in the three temperatures and
Newton's method finds their root; repeated with other seeds for the
sampling error.  The same machinery with T_par = T_perp held equal (two
balances: the translational and rotational energies) must reproduce the
paper's Maxwellian HCS of the tracer: the check of the averages against the
theory code.  --spin-dependent adds a wider family, whose anisotropy fades
at small spins (T_par(y) = T_perp + (T_par - T_perp)(1 - e^{-k y}),
y = I w^2 / (3 T_rot)), with the balance of E_par E_w (decaying at 2 zeta)
for its fourth parameter.  Prints one JSON line per seed and a summary.
"""
import json
import math
import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from tracer_check import pair_constants  # noqa: E402  (the one copy of the pair constants)

BIN = sys.argv[1] if len(sys.argv) > 1 else "bin"
N = int(sys.argv[sys.argv.index("--samples") + 1]) if "--samples" in sys.argv else 400000
SEEDS = ([int(x) for x in sys.argv[sys.argv.index("--seeds") + 1].split(",")]
         if "--seeds" in sys.argv else [1, 2, 3])

GAS = dict(m=1.0, s=1.0, n=0.01, q=0.4)
TR = dict(m=100.0, s=2.0, q=0.4)
EPS, BETA = 0.9, 0.5
SPIN = "--spin-dependent" in sys.argv  # also the family whose anisotropy fades at small spins


def paper_hcs():
    req = {"species": [{"name": "gas", "mass": GAS["m"], "diameter": GAS["s"],
                        "density": GAS["n"], "inertia": GAS["q"]},
                       {"name": "tracer", "mass": TR["m"], "diameter": TR["s"], "density": 0,
                        "inertia": TR["q"]}],
           "restitution": {"normal": EPS, "tangential": BETA}}
    p = subprocess.run([os.path.join(BIN, "granmix"), "temperatures"], input=json.dumps(req),
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit("granmix: %s" % p.stdout[:400])
    d = json.loads(p.stdout)
    g, t = d["species"]
    return g["T_tr"], g["T_rot"], t["T_tr"], t["T_rot"], d["cooling_rate"]


class Sample:
    """Fixed standard normals (common random numbers) for N collisions."""

    def __init__(self, seed):
        rng = np.random.default_rng(seed)
        self.zw = rng.normal(size=(N, 3))   # tracer spin
        self.zv = rng.normal(size=(N, 3))   # tracer velocity
        self.zc = rng.normal(size=(N, 3))   # gas velocity
        self.zg = rng.normal(size=(N, 3))   # gas spin
        e = rng.normal(size=(N, 3))
        self.e = e / np.linalg.norm(e, axis=1)[:, None]  # uniform contact vector


def productions(smp, T_par, T_perp, T_rot, Tg, Tgr, k_spin=None):
    """Per-tracer production rates of E_par, E_perp, E_w, E_par E_w and their
    means.  T_par is the temperature along the spin at large spins; with
    k_spin it relaxes to T_perp at small ones: T_par(y) = T_perp + (T_par -
    T_perp)(1 - e^{-k y}), y = I w^2 / (3 T_rot)."""
    m, s, mg, sg = TR["m"], TR["s"], GAS["m"], GAS["s"]
    pc = pair_constants(TR, GAS, EPS, BETA)
    I, Ig, s_ki, g2, alpha, eta = (pc[x] for x in ("I", "Ig", "s_ki", "g2", "alpha", "eta"))
    rate = GAS["n"] * s_ki ** 2 * g2 * 4 * math.pi
    W = math.sqrt(T_rot / I) * smp.zw
    wh = W / np.linalg.norm(W, axis=1)[:, None]
    zpar = np.sum(smp.zv * wh, axis=1)[:, None] * wh
    y = np.sum(smp.zw * smp.zw, axis=1) / 3
    tpar = (np.full(N, T_par) if k_spin is None
            else T_perp + (T_par - T_perp) * (1 - np.exp(-k_spin * y)))
    V = math.sqrt(T_perp / m) * (smp.zv - zpar) + np.sqrt(tpar / m)[:, None] * zpar
    c = math.sqrt(Tg / mg) * smp.zc
    w2 = math.sqrt(Tgr / Ig) * smp.zg
    e = smp.e
    u = V - c
    un = np.sum(u * e, axis=1)
    weight = rate * np.maximum(un, 0.0)

    def energies(V, W):
        wh = W / np.linalg.norm(W, axis=1)[:, None]
        vpar = np.sum(V * wh, axis=1)
        ep = 0.5 * m * vpar * vpar
        ew = 0.5 * I * np.sum(W * W, axis=1)
        return ep, 0.5 * m * np.sum(V * V, axis=1) - ep, ew, ep * ew

    before = energies(V, W)
    g = u - np.cross(e, s / 2 * W + sg / 2 * w2)
    gn = np.sum(g * e, axis=1)[:, None] * e
    D = alpha * gn + eta * (g - gn)
    V1 = V - D / m
    W1 = W - (s / (2 * I)) * np.cross(e, D)
    after = energies(V1, W1)
    J = [float(np.mean(weight * (a - b))) for a, b in zip(after, before, strict=True)]
    ew = 1.5 * T_rot * y
    # <E_par>, <E_perp>, <E_w>, <E_par E_w> of the ansatz (over the spins drawn)
    means = [float(np.mean(0.5 * tpar)), T_perp, 1.5 * T_rot, float(np.mean(0.5 * tpar * ew))]
    vv, ww = np.sum(V * V, axis=1), np.sum(W * W, axis=1)
    cos2 = np.sum(V * wh, axis=1) ** 2 / vv
    b = float(np.sum(vv * ww * (1.5 * cos2 - 0.5)) / np.sum(vv * ww))
    return J, means, b


def state(x, mode):
    """(T_par, T_perp, T_rot, k) of the unknowns x in each mode."""
    if mode == "isotropic":
        return math.exp(x[0]), math.exp(x[0]), math.exp(x[1]), None
    if mode == "anisotropic":
        return math.exp(x[0]), math.exp(x[1]), math.exp(x[2]), None
    return math.exp(x[0]), math.exp(x[1]), math.exp(x[2]), math.exp(x[3])


def solve(smp, start, zeta, Tg, Tgr, mode):
    """Newton on the logarithms (finite differences) for the balances
    J + d zeta <E> = 0 (d = 1 for the energies, 2 for E_par E_w)."""
    def F(x):
        Tpar, Tperp, Tr, k = state(x, mode)
        J, M, _ = productions(smp, Tpar, Tperp, Tr, Tg, Tgr, k)
        if mode == "isotropic":
            return np.array([(J[0] + J[1] + zeta * (M[0] + M[1])) / (zeta * (M[0] + M[1])),
                             (J[2] + zeta * M[2]) / (zeta * M[2])])
        d = [1, 1, 1, 2]
        n = 3 if mode == "anisotropic" else 4
        if not all(math.isfinite(v) and v > 0 for v in M[:n]):
            return np.full(n, 1e6)  # outside the family's range: "very far from a root"
        return np.array([(J[i] + d[i] * zeta * M[i]) / (zeta * M[i]) for i in range(n)])

    x = np.log(np.array(start, float))
    for _ in range(60):
        f = F(x)
        if np.max(np.abs(f)) < 1e-10:
            break
        Jm = np.empty((len(x), len(x)))
        for j in range(len(x)):
            h = np.zeros(len(x))
            h[j] = 1e-5
            Jm[:, j] = (F(x + h) - f) / 1e-5
        step = np.linalg.lstsq(Jm, f, rcond=None)[0]
        lam = 1.0
        while lam > 1e-3 and np.max(np.abs(F(x - lam * step))) >= np.max(np.abs(f)):
            lam /= 2
        x = x - lam * step
    Tpar, Tperp, Tr, k = state(x, mode)
    _, M, b = productions(smp, Tpar, Tperp, Tr, Tg, Tgr, k)
    Tt = 2 * (M[0] + M[1]) / 3
    return dict(T_tr=Tt / Tg, T_rot_over_T_tr=Tr / Tt, T_par_over_T_perp=Tpar / Tperp, k=k, b=b,
                residual=float(np.max(np.abs(F(x))))), x


def main():
    Tg, Tgr, Tt_p, Tr_p, zeta = paper_hcs()
    rows = []
    for seed in SEEDS:
        smp = Sample(seed)
        iso, _ = solve(smp, [Tt_p, Tr_p], zeta, Tg, Tgr, "isotropic")
        ani, xa = solve(smp, [Tt_p, Tt_p, Tr_p], zeta, Tg, Tgr, "anisotropic")
        row = dict(seed=seed, samples=N, isotropic=iso, anisotropic=ani)
        if SPIN:
            Tperp = math.exp(xa[1])
            row["spin_dependent"], _ = solve(smp, [Tperp / 5, Tperp, math.exp(xa[2]), 1.0], zeta,
                                             Tg, Tgr, "spin-dependent")
        rows.append(row)
        print(json.dumps(row))
    print(json.dumps(dict(paper=dict(T_tr=Tt_p / Tg, T_rot_over_T_tr=Tr_p / Tt_p))))
    for key in ("isotropic", "anisotropic") + (("spin_dependent",) if SPIN else ()):
        for q in ("T_tr", "T_rot_over_T_tr", "b"):
            v = np.array([r[key][q] for r in rows])
            print("%-15s %-16s %.5g +- %.2g (%d seeds)" % (key, q, v.mean(),
                  v.std(ddof=1) / math.sqrt(len(v)) if len(v) > 1 else float("nan"), len(v)))


if __name__ == "__main__":
    main()
