#!/usr/bin/python3
"""Beyond the first Sonine approximation, numerically: the second-Sonine
self-diffusion factor of a one-component gas that does not cool.

    /usr/bin/python3 tools/sonine2_check.py [--samples N]

The tagged-particle (Lorentz-Boltzmann) operator L of the gas, with partners
and spins Maxwellian, is projected on the trial functions
    phi_1 = V,   phi_2 = V (W^2 - 5/2),   W^2 = m V^2 / (2 T):
M_ab = -<phi_a . L phi_b> is a Monte-Carlo average of the collision rule
(velocities V, c and spins from Maxwellians, contact vectors uniform,
weighted by Theta(u.e)(u.e)).  Since <phi_2 . V> = 0, the Galerkin solution
gives D_2 / D_1 = 1 / (1 - M_12^2 / (M_11 M_22)); D_1 is the paper's (first
Sonine) value.  Only gases that do not cool are treated (eps = 1 and
beta = +-1); the terms the HCS adds (the anti-drag of the cooling frame)
are derived in docs/theory.md, section 2b, and the service's quadrature
(core/sonine2.c) includes them.  This Monte-Carlo is an independent check
of that quadrature where they vanish: 1.0175 +- 0.0005 against 59/58 =
1.01724 (elastic smooth) and 1.0173 +- 0.0004 against 1.01696 (elastic
perfectly rough).  Prints the factor with its Monte-Carlo error.

For elastic smooth spheres the factor is the classical second Chapman-Enskog
correction of self-diffusion, 59/58, which the simulation confirms
(docs/validation.md, smooth-elastic: D +1.5 +- 0.4 %, MSD +1.8 %).
"""
import math
import sys

import numpy as np


def factor(eps, beta, q=0.4, samples=4000000, seed=1):
    rng = np.random.default_rng(seed)
    m = s = T = 1.0
    inertia = q * m * s * s / 4
    m_red = m / 2
    alpha = m_red * (1 + eps)
    eta = m_red * q * (1 + beta) / (1 + q)
    V = rng.normal(0, math.sqrt(T / m), (samples, 3))
    c = rng.normal(0, math.sqrt(T / m), (samples, 3))
    w1 = rng.normal(0, math.sqrt(T / inertia), (samples, 3))
    w2 = rng.normal(0, math.sqrt(T / inertia), (samples, 3))
    e = rng.normal(0, 1, (samples, 3))
    e /= np.linalg.norm(e, axis=1)[:, None]
    u = V - c
    un = np.sum(u * e, axis=1)
    weight = np.where(un > 0, un, 0.0)
    g = u - np.cross(e, s / 2 * w1 + s / 2 * w2)
    gn = np.sum(g * e, axis=1)[:, None] * e
    V2 = V - (alpha * gn + eta * (g - gn)) / m

    def phis(X):
        W2 = m * np.sum(X * X, axis=1) / (2 * T)
        return [X, X * (W2 - 2.5)[:, None]]
    P, Pp = phis(V), phis(V2)
    M = np.zeros((2, 2))
    err = np.zeros((2, 2))
    for a in range(2):
        for b in range(2):
            x = -weight * np.sum(P[a] * (Pp[b] - P[b]), axis=1)
            M[a, b] = x.mean()
            err[a, b] = x.std() / math.sqrt(samples)
    M12 = 0.5 * (M[0, 1] + M[1, 0])
    delta = M12 ** 2 / (M[0, 0] * M[1, 1])
    # error of the factor from the error of M12 (the least certain element)
    d_err = 2 * delta * math.hypot(err[0, 1], err[1, 0]) / 2 / abs(M12)
    return 1 / (1 - delta), d_err / (1 - delta) ** 2


def main():
    n = int(sys.argv[sys.argv.index("--samples") + 1]) if "--samples" in sys.argv else 4000000
    print("| gas (no cooling) | D second Sonine / D first Sonine |")
    print("|---|---|")
    for label, eps, beta in (("elastic smooth (eps = 1, beta = -1)", 1.0, -1.0),
                             ("elastic perfectly rough (eps = beta = 1)", 1.0, 1.0)):
        f, e = factor(eps, beta, samples=n)
        print("| %s | %.4f ± %.4f |" % (label, f, e))


if __name__ == "__main__":
    main()
