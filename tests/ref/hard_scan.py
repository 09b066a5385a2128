#!/usr/bin/python3
"""Random hard cases with their true answers (mpmath, reference.py):

    /usr/bin/python3 tests/ref/hard_scan.py > tests/ref/hard_scan.json

A few hundred HCS requests drawn (fixed seed) from the regions where double
precision struggles: near-elastic nearly smooth particles (1 - eps and
1 + beta down to 1e-10), tiny and zero moments of inertia, lengths,
densities, masses and temperatures across the double range, heavy rough
tracers, nearly elastic rough particles (1 - eps, 1 - beta down to 1e-14),
5 to 12 nearly smooth species, combinations (a heavy tracer or a mass
ratio with nearly smooth particles or a tiny moment of inertia), and single
species anywhere in (eps, beta, q).  Each is solved by pseudo-transient continuation at 50+
digits (reference.hcs_ptc); every tenth again at 25 more digits, which must
agree to 1e-30.  The check (compare.py scan) requires an answer for every
case and meta.error_estimate >= the true relative error of every number.
Progress goes to stderr; about 3 minutes on one core.
"""

import json
import math
import os
import random
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from mpmath import mp, mpf  # noqa: E402

import reference as R  # noqa: E402
from cases import fl  # noqa: E402  (mpf/None -> JSON float/None)

T0 = time.time()
SEED = 13


def log(msg):
    sys.stderr.write("[%7.1fs] %s\n" % (time.time() - T0, msg))
    sys.stderr.flush()




def g(v):
    """A double with 6 significant digits (a number a user might type).
    Restitution near +-1 is drawn as 1 - g(d) or -1 + g(d), so that the
    deficit d keeps its digits."""
    return float("%.6g" % v)


def log_uniform(rng, a, b):
    return 10.0 ** rng.uniform(a, b)


def species(mass, diameter, density, inertia, **kw):
    d = {"mass": g(mass), "diameter": g(diameter), "density": g(density), "inertia": inertia}
    d.update(kw)
    return d


def near_smooth(rng):
    sp = [species(1, 1, log_uniform(rng, -3, -1.7), g(rng.uniform(0.05, 0.66))),
          species(log_uniform(rng, 0, 2), log_uniform(rng, -0.2, 0.4),
                  log_uniform(rng, -3, -2), g(rng.uniform(0.05, 0.66)))]
    eps = 1.0 if rng.random() < 0.35 else 1 - g(log_uniform(rng, -10, -3))
    beta = -1 + g(log_uniform(rng, -10, -2))
    return sp, eps, beta


def tiny_inertia(rng):
    q = g(log_uniform(rng, -30, -8))
    if rng.random() < 0.3:
        sp = [species(1, 1, 0.01, q)]
    else:
        sp = [species(1, 1, log_uniform(rng, -2.5, -1.7), q),
              species(log_uniform(rng, -1, 1), log_uniform(rng, -0.2, 0.3),
                      log_uniform(rng, -2.5, -1.7), g(rng.uniform(0.1, 0.6)))]
    eps = 1.0 if rng.random() < 0.3 else g(rng.uniform(0.3, 1.0))
    beta = 1.0 if rng.random() < 0.3 else g(rng.uniform(-0.9, 1.0))
    return sp, eps, beta


def zero_inertia(rng):
    n = rng.choice((1, 2, 2, 3))
    sp = []
    for k in range(n):
        q = 0 if (k == 0 or rng.random() < 0.4) else g(rng.uniform(0.1, 0.66))
        sp.append(species(1 if k == 0 else log_uniform(rng, -1, 1.5),
                          1 if k == 0 else log_uniform(rng, -0.2, 0.3),
                          log_uniform(rng, -3, -1.7), q))
    eps = 1.0 if rng.random() < 0.4 else g(rng.uniform(0.3, 1.0))
    beta = g(rng.uniform(-0.99, 1.0)) if rng.random() < 0.8 else rng.choice((1.0, -1.0))
    return sp, eps, beta


def extreme_scales(rng):
    sigma = log_uniform(rng, -100, 100)
    phi = log_uniform(rng, -5, -1.5)
    kind = rng.random()
    if kind < 0.3:  # lengths: density follows so that phi is sensible
        dens = phi * 6 / math.pi / sigma ** 3
        if not (1e-300 < dens < 1e300):
            sigma, dens = 1.0, phi * 6 / math.pi
    elif kind < 0.6:  # densities alone
        sigma, dens = 1.0, log_uniform(rng, -300, -3)
    else:  # very dilute gas of tiny or huge particles
        sigma = log_uniform(rng, -100, 1)
        dens = log_uniform(rng, -30, 0) * min(1.0, 0.01 / sigma ** 3) if sigma > 1e-50 else \
            log_uniform(rng, -250, 0)
    mass = log_uniform(rng, -100, 100) if rng.random() < 0.4 else 1.0
    T = log_uniform(rng, -250, 250) if rng.random() < 0.6 else 1.0
    sp = [species(mass, sigma, dens, g(rng.uniform(0, 0.66)), T_tr=g(T))]
    if rng.random() < 0.5:
        sp.append(species(mass * log_uniform(rng, -1, 1), sigma * log_uniform(rng, -0.2, 0.3),
                          dens * log_uniform(rng, -1, 0), g(rng.uniform(0.1, 0.66))))
    eps = g(rng.uniform(0.2, 1.0))
    beta = g(rng.uniform(-0.95, 1.0))
    return sp, eps, beta


def tracer(rng):
    m = log_uniform(rng, 1, 4)
    sp = [species(1, 1, log_uniform(rng, -3, -1.7), 0.4),
          species(m, m ** (1 / 3) * rng.uniform(0.5, 2), 0, g(rng.uniform(0.1, 0.66)))]
    eps = g(rng.uniform(0.8, 1.0)) if rng.random() < 0.8 else 1.0
    beta = 1.0 if rng.random() < 0.3 else g(rng.uniform(-0.99, 1.0))
    return sp, eps, beta


def near_elastic_rough(rng):
    """eps and beta both close to 1: the cooling is a small difference."""
    sp = [species(1, 1, log_uniform(rng, -3, -1.7), g(rng.uniform(0.05, 0.66))),
          species(log_uniform(rng, -1, 2), log_uniform(rng, -0.2, 0.4),
                  log_uniform(rng, -3, -2), g(rng.uniform(0.05, 0.66)))]
    eps = 1.0 if rng.random() < 0.3 else 1 - g(log_uniform(rng, -14, -4))
    beta = 1.0 if (eps != 1.0 and rng.random() < 0.3) else 1 - g(log_uniform(rng, -14, -4))
    return sp, eps, beta


def many_near_smooth(rng):
    """5 to 12 species, nearly smooth, nearly elastic."""
    n = rng.randint(5, 12)
    sp = [species(1 if k == 0 else log_uniform(rng, -1, 1.5),
                  1 if k == 0 else log_uniform(rng, -0.2, 0.3),
                  log_uniform(rng, -3.5, -2.5), g(rng.uniform(0.05, 0.66))) for k in range(n)]
    eps = 1.0 if rng.random() < 0.4 else 1 - g(log_uniform(rng, -9, -3))
    beta = -1 + g(log_uniform(rng, -10, -3))
    return sp, eps, beta


def combined(rng):
    """Two hard features at once: a heavy tracer or a mass ratio with
    nearly smooth particles or a tiny moment of inertia."""
    m = log_uniform(rng, 1, 5)
    q = g(log_uniform(rng, -25, -8)) if rng.random() < 0.5 else g(rng.uniform(0.1, 0.6))
    tracer_density = 0 if rng.random() < 0.5 else log_uniform(rng, -6, -3)
    sp = [species(1, 1, log_uniform(rng, -3, -1.7), 0.4),
          species(m, m ** (1 / 3), tracer_density, q)]
    if rng.random() < 0.5:
        sp.reverse()
    eps = g(rng.uniform(0.7, 1.0)) if rng.random() < 0.7 else 1.0
    beta = -1 + g(log_uniform(rng, -9, -2)) if rng.random() < 0.6 else g(rng.uniform(-0.5, 1))
    return sp, eps, beta


def single(rng):
    """One species anywhere: q down to 1e-6, eps and beta near their ends."""
    q = g(rng.uniform(0.01, 0.66)) if rng.random() < 0.5 else g(log_uniform(rng, -6, -1))
    r = rng.random()
    eps = g(rng.uniform(0, 1)) if r < 0.4 else (1 - g(log_uniform(rng, -8, -1)) if r < 0.8 else 1.0)
    r = rng.random()
    beta = g(rng.uniform(-1, 1)) if r < 0.4 else (
        -1 + g(log_uniform(rng, -8, -1)) if r < 0.7 else 1 - g(log_uniform(rng, -8, -1)))
    sigma = log_uniform(rng, -1, 1)
    return [species(log_uniform(rng, -3, 3), sigma,
                    0.05 / sigma ** 3 * rng.uniform(0.01, 1), q)], eps, beta


CATEGORIES = (("near_smooth", near_smooth, 90), ("tiny_inertia", tiny_inertia, 60),
              ("zero_inertia", zero_inertia, 40), ("extreme_scales", extreme_scales, 60),
              ("tracer", tracer, 60), ("near_elastic_rough", near_elastic_rough, 30),
              ("many_near_smooth", many_near_smooth, 15), ("combined", combined, 40),
              ("single", single, 60))


def solve(req, dps):
    mix = R.Mixture(req)
    h = R.HCS(mix, T1=req["species"][0].get("T_tr"), dps=dps, solver="ptc")
    return mix, h


def main():
    rng = random.Random(SEED)
    cases = []
    for cat, draw, count in CATEGORIES:
        for j in range(count):
            sp, eps, beta = draw(rng)
            req = {"species": sp, "restitution": {"normal": eps, "tangential": beta}}
            qmin = min([s["inertia"] for s in sp if s["inertia"] > 0] or [1])
            dps = 50 + int(-math.log10(qmin))
            with mp.workdps(dps):
                try:
                    mix, h = solve(req, dps)
                except (RuntimeError, ZeroDivisionError, ValueError) as e:
                    log("%s_%d: no reference (%s): skipped" % (cat, j, e))
                    continue
                tv = min(h.tauv)
                req["times"] = [g(tv * 1e-3), g(tv), g(tv * 1e4)]
                if not all(0 < t < 1e300 for t in req["times"]):
                    log("%s_%d: times out of range: skipped" % (cat, j))
                    continue
                if j % 10 == 0:  # the reference against itself at more digits
                    with mp.workdps(dps + 25):
                        _, h2 = solve(req, dps + 25)
                        d = max(abs(a / b - 1) for a, b in zip(h.Ttr + [v for v in h.Trot if v],
                                                               h2.Ttr + [v for v in h2.Trot if v]))
                        if d > mpf(10) ** -30:
                            raise RuntimeError("%s_%d: reference not converged (%s)" % (cat, j, d))
                spx = []
                try:
                    for k in range(mix.N):
                        spx.append({"T_tr": fl(h.Ttr[k]), "T_rot": fl(h.Trot[k]),
                                    "tau_v": fl(h.tauv[k]), "D": fl(h.D[k]),
                                    "msd": [fl(h.msd(k, t)) for t in req["times"]]})
                    exp = {"species": spx, "cooling_rate": fl(h.xi), "tau0": fl(h.tau0),
                           "msd_total": [fl(h.msd_total(t)) for t in req["times"]]}
                except ValueError:
                    log("%s_%d: a value outside the double range: skipped" % (cat, j))
                    continue
            cases.append({"name": "%s_%d" % (cat, j), "endpoint": "msd", "request": req,
                          "expected": exp})
            log("%s_%d xi=%s" % (cat, j, mp.nstr(h.xi, 6)))
    out = {"description": "random hard HCS cases with mpmath reference values; regenerate "
                          "with /usr/bin/python3 tests/ref/hard_scan.py (seed %d)" % SEED,
           "mpmath": __import__("mpmath").__version__, "cases": cases}
    json.dump(out, sys.stdout, indent=0)
    sys.stdout.write("\n")
    log("%d cases" % len(cases))


if __name__ == "__main__":
    main()
