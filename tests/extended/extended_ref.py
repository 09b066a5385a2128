"""Plain-Python re-implementations of the extended model's memory
(docs/theory.md, sections 2 and 2b), shared by check.py (HCS starts) and
given_check.py (given starts): the precession average by Simpson
quadrature, the second-Sonine factor with numpy and other quadrature rules
than core/sonine2.c, the closed-form HCS MSD."""
import math

import numpy as np
from scipy.optimize import brentq, root


def pair_tables(req):
    sp = req["species"]
    n = len(sp)
    rest = req["restitution"]
    eps = [[rest["normal"]] * n for _ in range(n)]
    beta = [[rest["tangential"]] * n for _ in range(n)]
    names = [s.get("name", str(k + 1)) for k, s in enumerate(sp)]
    for pr in rest.get("pairs", []):
        a, b = [x if isinstance(x, int) else names.index(x) for x in pr["species"]]
        for u, v in ((a, b), (b, a)):
            eps[u][v] = pr.get("normal", eps[u][v])
            beta[u][v] = pr.get("tangential", beta[u][v])
    m = [s["mass"] for s in sp]
    sig = [s["diameter"] for s in sp]
    dens = [s["density"] for s in sp]
    q = [s.get("inertia", 0.4) for s in sp]
    phi = math.pi / 6 * sum(d * s ** 3 for d, s in zip(dens, sig))
    s2 = sum(d * s ** 2 for d, s in zip(dens, sig))
    return n, m, sig, dens, q, eps, beta, phi, s2


def maxwell_dephased(c):
    """<x^2/(c^2+x^2)> over (4/sqrt(pi)) x^2 exp(-x^2), Simpson on [0, 12]."""
    N = 20000
    h = 12.0 / N
    tot = 0.0
    for j in range(N + 1):
        x = j * h
        f = 4 / math.sqrt(math.pi) * x * x * math.exp(-x * x) * x * x / (c * c + x * x)
        tot += f * (1 if j in (0, N) else (4 if j % 2 else 2))
    return tot * h / 3


def closure_family(ans):
    """The family of a mixture-of-Maxwellians answer (meta.hcs.closure)."""
    return ans["meta"]["hcs"]["closure"]


def closure_params(s, family="lognormal_mixture"):
    """(m1, s1, m2, s2, c) of a species of a mixture-of-Maxwellians answer
    (docs/theory.md 6.9), read back from its temperatures and cumulants.
    The ansatz is its 5 x 5 rule, so its moments are the rule's: with
    f(s) = sum_a w_a e^(s z_a),
    log-normal (c = r): theta_v = e^(m1 + s1 z_a), theta_w =
    e^(m2 + s2 (r z_a + r' z_b)), r' = (1 - r^2)^(1/2); T_tr = e^m1 f(s1),
    1 + a20 = f(2 s1) / f(s1)^2, T_rot = e^m2 f(s2 r) f(s2 r'),
    1 + a02 = f(2 s2 r) f(2 s2 r') / (f(s2 r) f(s2 r'))^2,
    1 + a11 = f(s1 + s2 r) / (f(s1) f(s2 r));
    coupled (c = lam): theta_w = e^(m2 + s2 z_b), theta_v = e^(m1 + s1 z_a)
    (1 - lam + lam Y_b), Y_b = e^(s2 z_b - s2^2/2); with g1 = <Y>, g2 = <Y^2>
    (rule averages), L1 = 1 - lam + lam g1: T_rot = e^m2 f(s2),
    1 + a02 = f(2 s2) / f(s2)^2, 1 + a11 = ((1 - lam) f(s2) + lam e^(-s2^2/2)
    f(2 s2)) / (f(s2) L1), 1 + a20 = f(2 s1) / f(s1)^2 ((1 - lam)^2 +
    2 lam (1 - lam) g1 + lam^2 g2) / L1^2, T_tr = e^m1 f(s1) L1.
    Solved here (the closed forms e^(s^2) hold only to the rule's truncation,
    2e-3 to 7e-3 at the widest spreads)."""
    z, w = gh_prob(5)

    def f(x):
        return float(np.sum(w * np.exp(x * z)))

    def spread(a):
        return brentq(lambda x: f(2 * x) / f(x) ** 2 - 1 - a, 1e-9, 5.0, xtol=1e-15, rtol=1e-15)

    c = s["cumulants"]
    if s["T_rot"] is None or c["a02"] is None:
        s1 = spread(c["a20"])
        return math.log(s["T_tr"] / f(s1)), s1, 0.0, 0.0, 0.0
    if family == "coupled_mixture":
        s2 = spread(c["a02"])
        g1 = f(s2) * math.exp(-s2 * s2 / 2)
        g2 = f(2 * s2) * math.exp(-s2 * s2)

        def a11_of(lam):
            L1 = 1 - lam + lam * g1
            return ((1 - lam) * f(s2) + lam * math.exp(-s2 * s2 / 2) * f(2 * s2)) / (f(s2) * L1) - 1

        lam = brentq(lambda x: a11_of(x) - c["a11"], 0.0, 1.0, xtol=1e-16, rtol=1e-15)
        L1 = 1 - lam + lam * g1
        L2 = (1 - lam) ** 2 + 2 * lam * (1 - lam) * g1 + lam * lam * g2
        s1 = spread((1 + c["a20"]) * L1 * L1 / L2 - 1)
        return (math.log(s["T_tr"] / (f(s1) * L1)), s1, math.log(s["T_rot"] / f(s2)), s2, lam)
    s1 = spread(c["a20"])
    m1 = math.log(s["T_tr"] / f(s1))

    def spin(v):
        s2, r = v
        rc = math.sqrt(1 - r * r)
        return [f(2 * s2 * r) * f(2 * s2 * rc) / (f(s2 * r) * f(s2 * rc)) ** 2 - 1 - c["a02"],
                f(s1 + s2 * r) / (f(s1) * f(s2 * r)) - 1 - c["a11"]]

    s2g = math.sqrt(math.log1p(c["a02"]))
    sol = root(spin, [s2g, math.log1p(c["a11"]) / (s1 * s2g)], method="hybr", tol=1e-14)
    s2, r = sol.x
    if max(abs(x) for x in spin(sol.x)) > 1e-13:
        raise ValueError("closure_params: the spin spread is not recovered (%s)" % sol.message)
    m2 = math.log(s["T_rot"] / (f(s2 * r) * f(s2 * math.sqrt(1 - r * r))))
    return m1, s1, m2, s2, r


def closure_components(s, family="lognormal_mixture"):
    """(weight, theta_v, theta_w) of every component of a species of a
    mixture-of-Maxwellians answer: its 5 x 5 rule (5 components, theta_w
    None, without rotation), the parameters read back by closure_params."""
    m1, s1, m2, s2, c = closure_params(s, family)
    z, w = gh_prob(5)
    if s["T_rot"] is None or s["cumulants"]["a02"] is None:
        return [(w[a], math.exp(m1 + s1 * z[a]), None) for a in range(5)]
    out = []
    for a in range(5):
        for b in range(5):
            if family == "coupled_mixture":
                tw = math.exp(m2 + s2 * z[b])
                tv = math.exp(m1 + s1 * z[a]) * (1 - c + c * math.exp(s2 * z[b] - s2 * s2 / 2))
            else:
                tv = math.exp(m1 + s1 * z[a])
                tw = math.exp(m2 + s2 * (c * z[a] + math.sqrt(1 - c * c) * z[b]))
            out.append((w[a] * w[b], tv, tw))
    return out


def closure_tau_v(req, ans):
    """tau_v of every species when the HCS is the mixture of Maxwellians:
    the first-Sonine drag with that state as the reference,
    1/tau_v = sum_i A_ki <T_c (T_c/m_k + T_d/m_i)^(1/2)> / <T_c> - xi/2, the
    averages over both particles' components (the 5-point rules, as the
    ansatz is defined), A_ki = (m_ki/m_k) nu0_ki (1 + eps + q(1 + beta)/(1 + q))."""
    n, m, sig, dens, q, eps, beta, phi, s2 = pair_tables(req)
    fam = closure_family(ans)
    comp = [closure_components(s, fam) for s in ans["species"]]
    out = []
    for k in range(n):
        wk = np.array([c[0] for c in comp[k]])
        Tk = np.array([c[1] for c in comp[k]])
        nu = 0.0
        for i in range(n):
            mki = m[k] * m[i] / (m[k] + m[i])
            qki = 0.0 if q[k] == 0 or q[i] == 0 else q[k] * q[i] * (m[k] + m[i]) / (q[k] * m[k] + q[i] * m[i])
            ski = (sig[k] + sig[i]) / 2
            g2 = 1 / (1 - phi) + sig[k] * sig[i] * math.pi * s2 / (4 * ski * (1 - phi) ** 2)
            if req.get("pair_correlation") == "dilute":
                g2 = 1.0
            nu0 = 4 * math.sqrt(2 * math.pi) / 3 * dens[i] * ski ** 2 * g2
            A = mki / m[k] * nu0 * (1 + eps[k][i] + qki * (1 + beta[k][i]) / (1 + qki))
            wi = np.array([c[0] for c in comp[i]])
            Ti = np.array([c[1] for c in comp[i]])
            avg = np.sum(np.outer(wk * Tk, wi) * np.sqrt(Tk[:, None] / m[k] + Ti[None, :] / m[i]))
            nu += A * avg / np.sum(wk * Tk)
        out.append(1 / (nu - ans["cooling_rate"] / 2))
    return out


def closure_dephased(req, s, k, c_of_omega0, family="lognormal_mixture"):
    """The dephased fraction over the mixture of Maxwellians: each component
    (theta_v, theta_w) precesses at its own |w| (Maxwellian at theta_w), its
    velocity correlation weighted by theta_v; c_of_omega0(w0) gives the
    argument of the Maxwellian fraction for a spin scale w0."""
    n, m, sig, dens, q, eps, beta, phi, s2 = pair_tables(req)
    inertia = q[k] * m[k] * sig[k] ** 2 / 4
    num = den = 0.0
    for wt, tv, tw in closure_components(s, family):
        num += wt * tv * maxwell_dephased(c_of_omega0(math.sqrt(2 * tw / inertia)))
        den += wt * tv
    return num / den


def extended_taus(req, th, xi_rot=None, closure=None):
    """tau_v,ext and the two memory times per species from the paper's
    answer th (temperatures, tau_v, cooling rate); xi_rot: each species'
    rotational cooling rate instead of the common one (a given start);
    closure: the mixture-of-Maxwellians answer whose state is the HCS (its
    dephasing averaged over that state, closure_dephased)."""
    n, m, sig, dens, q, eps, beta, phi, s2 = pair_tables(req)
    xi_common = th["cooling_rate"] or 0.0
    out = []
    for k in range(n):
        sk = th["species"][k]
        tau_v = sk["tau_v"]
        if sk["T_rot"] is None or q[k] == 0:
            out.append((tau_v, tau_v, tau_v))
            continue
        kappa = gw = 0.0
        for i in range(n):
            mki = m[k] * m[i] / (m[k] + m[i])
            qki = 0.0 if q[k] == 0 or q[i] == 0 else q[k] * q[i] * (m[k] + m[i]) / (q[k] * m[k] + q[i] * m[i])
            eta = mki * qki * (1 + beta[k][i]) / (1 + qki)
            ski = (sig[k] + sig[i]) / 2
            g2 = 1 / (1 - phi) + sig[k] * sig[i] * math.pi * s2 / (4 * ski * (1 - phi) ** 2)
            if req.get("pair_correlation") == "dilute":
                g2 = 1.0
            kappa += math.pi / 3 * sig[k] / m[k] * eta * dens[i] * ski ** 2 * g2
            nu = 4 * math.sqrt(2 * math.pi) / 3 * dens[i] * ski ** 2 * g2 * math.sqrt(
                sk["T_tr"] / m[k] + th["species"][i]["T_tr"] / m[i])
            gw += nu * eta / (m[k] * q[k])
        xi = xi_common if xi_rot is None else xi_rot[k]
        gw = max(gw - xi / 2, 0.0)
        w0 = math.sqrt(2 * sk["T_rot"] / (q[k] * m[k] * sig[k] ** 2 / 4))
        g = 1 / tau_v
        b = kappa * w0
        if b == 0:
            out.append((tau_v, tau_v, tau_v))
            continue
        if closure is None:
            p = maxwell_dephased((g + gw) / b)
        else:
            p = closure_dephased(req, closure["species"][k], k, lambda w: (g + gw) / (kappa * w),
                                 closure_family(closure))
        tau = (1 - 2 * p / 3) / (g + 2 * gw * p / 3)
        out.append((tau, tau / (1 - 2 * p / 3), tau * (1 - p) / (1 - 2 * p / 3)))
    return out


def pair_consts(req, th, k, i):
    """alpha/m_k, eta/m_k and n_i sigma_ki^2 g2_ki of the pair (k, i)."""
    n, m, sig, dens, q, eps, beta, phi, s2 = pair_tables(req)
    mki = m[k] * m[i] / (m[k] + m[i])
    qki = 0.0 if q[k] == 0 or q[i] == 0 else q[k] * q[i] * (m[k] + m[i]) / (q[k] * m[k] + q[i] * m[i])
    alpha = mki * (1 + eps[k][i])
    eta = mki * qki * (1 + beta[k][i]) / (1 + qki)
    ski = (sig[k] + sig[i]) / 2
    g2 = 1 / (1 - phi) + sig[k] * sig[i] * math.pi * s2 / (4 * ski * (1 - phi) ** 2)
    if req.get("pair_correlation") == "dilute":
        g2 = 1.0
    return alpha / m[k], eta / m[k], dens[i] * ski ** 2 * g2


def gh_prob(npts):
    x, w = np.polynomial.hermite_e.hermegauss(npts)
    return x, w / w.sum()


def sonine2_factor(req, th, k):
    """D_2 / D_1 of species k: the projection of the tagged-particle
    operator (collisions with Maxwellian partners and spins, and the
    anti-drag of the reduced frame) on v and v (v^2/(2 theta) - 5/2)."""
    n, m, sig, dens, q, eps, beta, phi, s2 = pair_tables(req)
    sk = th["species"]
    thk = sk[k]["T_tr"] / m[k]
    xr, wr = gh_prob(4)
    xw, ww = gh_prob(3)
    xc, wc = np.polynomial.legendre.leggauss(6)
    xc, wc = 0.5 * (xc + 1), 0.5 * wc
    phis = 2 * math.pi * (np.arange(3) + 0.25) / 3
    M = np.zeros(4)
    tad = 0.0
    for i in range(n):
        a, b, pre = pair_consts(req, th, k, i)
        if pre == 0:
            continue
        thi = sk[i]["T_tr"] / m[i]
        su2 = thk + thi
        su = math.sqrt(su2)
        mu, sr = thk / su2, math.sqrt(thk * thi / su2)
        sw2 = 0.0
        for j in (k, i):
            if sk[j]["T_rot"] is not None and q[j] > 0:
                sw2 += sk[j]["T_rot"] / (q[j] * m[j])
        sw = math.sqrt(sw2) if b != 0 else 0.0
        tad += 4 * math.sqrt(2 * math.pi) / 3 * pre * math.sqrt(su2) * (a + b)
        # grids: contact vectors (cos, phi), spins W (3^3), r (4^3)
        C, P = np.meshgrid(xc, phis, indexing="ij")
        WC = np.meshgrid(wc, np.ones_like(phis), indexing="ij")[0] * (2 * math.pi / len(phis))
        ST = np.sqrt(1 - C * C)
        E = np.stack([ST * np.cos(P), ST * np.sin(P), C], -1).reshape(-1, 3)
        wE = (WC * C).reshape(-1)
        Wg = np.stack(np.meshgrid(xw, xw, xw, indexing="ij"), -1).reshape(-1, 3) * sw
        wW = np.einsum("a,b,c->abc", ww, ww, ww).reshape(-1)
        R = np.stack(np.meshgrid(xr, xr, xr, indexing="ij"), -1).reshape(-1, 3) * sr
        wR = np.einsum("a,b,c->abc", wr, wr, wr).reshape(-1)
        xu, wu = np.polynomial.legendre.leggauss(32)
        L = 10 * su
        xu, wu = 0.5 * L * (xu + 1), 0.5 * L * wu
        for U, wU in zip(xu, wu, strict=True):
            wrad = wU * 4 * math.pi * U ** 2 * math.exp(-0.5 * U * U / su2) / (2 * math.pi * su2) ** 1.5 * U
            u = np.array([0.0, 0.0, U])
            eW = np.cross(E[:, None, :], Wg[None, :, :])          # (nE, nW, 3)
            dv = (-b * u)[None, None, :] - (a - b) * (U * E[:, 2])[:, None, None] * E[:, None, :] + b * eW
            v = (mu * u)[None, :] + R                                # (nR, 3)
            vp = v[None, None, :, :] + dv[:, :, None, :]             # (nE, nW, nR, 3)

            def ps(x):
                f = np.sum(x * x, -1) / (2 * thk) - 2.5
                return x, x * f[..., None]
            p1, p2 = ps(v)
            q1, q2 = ps(vp)
            wt = wrad * wE[:, None, None] * wW[None, :, None] * wR[None, None, :]
            for ab, (pa, qb, pb) in enumerate(((p1, q1, p1), (p1, q2, p2), (p2, q1, p1), (p2, q2, p2))):
                M[ab] += pre * np.sum(wt * np.sum(pa[None, None] * (qb - pb[None, None]), -1))
    xh = tad - 1 / sk[k]["tau_v"]
    M += xh * np.array([3 * thk, 15 * thk, 0.0, 22.5 * thk])
    return 1 / (1 - M[1] * M[2] / (M[0] * M[3]))


def msd_hcs(t, D, tau, tau0):
    if tau0 is None:
        return 6 * D * t - 6 * D * tau * (1 - math.exp(-t / tau))
    return 6 * D * tau0 * math.log1p(t / tau0) + 6 * D * tau * ((1 + t / tau0) ** (-tau0 / tau) - 1)
