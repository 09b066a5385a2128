#!/usr/bin/python3
"""Is the heavy rough tracer's large deviation physics?  An independent
check of the simulation and of the theory code.

    python3 tools/tracer_check.py BIN_DIR [--tracers N] [--seed S]

The set-up needs no cooling, so that everything is stationary and simple: a
gas of elastic, perfectly rough spheres (m = 1, sigma = 1, n = 0.01, q = 0.4;
eps = beta = 1 among themselves: it keeps a Maxwellian at T_tr = T_rot = 1
for ever) and a rough tracer (m = 100, sigma = 2, q = 0.4, density 0) whose
collisions with the gas have eps = 0.9, beta = 0.5 (per-pair restitution).
The tracer heats up to a steady state far above the gas temperature and
spins fast, as in the cooling case of docs/validation.md.

Three independent answers for the tracer's MSD:
  1. the project's DSMC (granmix simulate, tracers as test particles);
  2. a test-particle Monte-Carlo written here from the collision rule alone
     (numpy; no code shared with core/): exact exponential waiting times
     with the rate n sigma^2 g2 pi <|V - c|> (closed form for a Maxwellian
     bath), partners drawn with density |V - c| f_M(c), contact vectors with
     density Theta(u.e)(u.e), free flights integrated exactly;
  3. the theories: the paper's D = T tau_v / m (granmix diffusion at the
     steady temperatures, which are found from granmix's own cooling rates)
     and the extended model's precession formula re-implemented here
     (docs/theory.md, section 2).
Prints a table; 1 and 2 must agree within their errors for the simulation
to be trusted, and the theory lines show how far each model is.
"""
import json
import math
import os
import subprocess
import sys

import numpy as np

BIN = sys.argv[1] if len(sys.argv) > 1 else "bin"
N_TR = int(sys.argv[sys.argv.index("--tracers") + 1]) if "--tracers" in sys.argv else 4000
SEED = int(sys.argv[sys.argv.index("--seed") + 1]) if "--seed" in sys.argv else 3

GAS = dict(m=1.0, s=1.0, n=0.01, q=0.4)
TR = dict(m=100.0, s=2.0, q=0.4)
EPS, BETA = 0.9, 0.5


def pair_constants(tr, gas, eps, beta):
    """The tracer-gas pair's constants of the collision rule (docs/theory.md):
    the inertias, the contact distance, the contact value g2 of the pair
    correlation (gas of density gas["n"], tracer at zero density), and the
    normal and tangential impulse factors at restitution eps, beta."""
    m, s, q = tr["m"], tr["s"], tr["q"]
    mg, sg, qg = gas["m"], gas["s"], gas["q"]
    s_ki = (s + sg) / 2
    phi = math.pi / 6 * gas["n"] * sg ** 3
    m_ki = m * mg / (m + mg)
    q_ki = q * qg * (m + mg) / (q * m + qg * mg)
    return dict(I=q * m * s * s / 4, Ig=qg * mg * sg * sg / 4, s_ki=s_ki,
                g2=1 / (1 - phi) + s * sg * math.pi * gas["n"] * sg ** 2 / (4 * s_ki * (1 - phi) ** 2),
                alpha=m_ki * (1 + eps), eta=m_ki * q_ki * (1 + beta) / (1 + q_ki))


def granmix(endpoint, req):
    p = subprocess.run([os.path.join(BIN, "granmix"), endpoint], input=json.dumps(req),
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit("granmix %s: %s" % (endpoint, p.stdout[:400]))
    return json.loads(p.stdout)


def request(T_tr, T_rot, times=None):
    r = {"species": [{"name": "gas", "mass": GAS["m"], "diameter": GAS["s"], "density": GAS["n"],
                      "inertia": GAS["q"], "T_tr": 1.0, "T_rot": 1.0},
                     {"name": "tracer", "mass": TR["m"], "diameter": TR["s"], "density": 0,
                      "inertia": TR["q"], "T_tr": T_tr, "T_rot": T_rot}],
         "restitution": {"normal": 1, "tangential": 1,
                         "pairs": [{"species": ["gas", "tracer"], "normal": EPS,
                                    "tangential": BETA}]},
         "start": "given"}
    if times is not None:
        r["times"] = times
    return r


def steady_temperatures():
    """The tracer's T_tr, T_rot where granmix's cooling rates vanish
    (Newton in log temperatures with a numerical Jacobian)."""
    x = np.log([3000.0, 1.5e6])

    def rates(x):
        d = granmix("temperatures", request(math.exp(x[0]), math.exp(x[1])))
        s = d["species"][1]
        return np.array([s["cooling_rate_tr"], s["cooling_rate_rot"]])
    for _ in range(40):
        f = rates(x)
        J = np.empty((2, 2))
        for j in range(2):
            dx = np.zeros(2)
            dx[j] = 1e-6
            J[:, j] = (rates(x + dx) - f) / 1e-6
        step = np.linalg.solve(J, -f)
        x = x + np.clip(step, -2, 2)
        if np.max(np.abs(step)) < 1e-12:
            break
    return math.exp(x[0]), math.exp(x[1])


# ---- the independent test-particle Monte-Carlo --------------------------

def mean_rel_speed(V):
    """<|V - c|> for c ~ Maxwellian of the gas (T = 1, m = 1), closed form."""
    s = math.sqrt(1.0 / GAS["m"])
    x = np.maximum(np.linalg.norm(V, axis=1) / s, 1e-12)
    erf = np.vectorize(math.erf)(x / math.sqrt(2))
    return s * (math.sqrt(2 / math.pi) * np.exp(-x * x / 2) + (x + 1 / x) * erf)


def monte_carlo(T_tr, T_rot, times, rng):
    m, s = TR["m"], TR["s"]
    mg, sg = GAS["m"], GAS["s"]
    pc = pair_constants(TR, GAS, EPS, BETA)
    I, Ig, s_ki, g2, alpha, eta = (pc[x] for x in ("I", "Ig", "s_ki", "g2", "alpha", "eta"))
    pref = GAS["n"] * s_ki ** 2 * g2 * math.pi
    N = N_TR
    V = rng.normal(0, math.sqrt(T_tr / m), (N, 3))
    W = rng.normal(0, math.sqrt(T_rot / I), (N, 3))
    R = np.zeros((N, 3))
    V0 = V.copy()
    t = np.zeros(N)
    times = np.asarray(times)
    msd = np.zeros((len(times), N))
    T_obs = np.zeros(len(times))
    vacf = np.zeros((len(times), N))
    t_next = rng.exponential(1.0, N) / (pref * mean_rel_speed(V))
    done = np.zeros(N, bool)
    collisions = 0
    while not done.all():
        act = ~done
        # record the observation times inside this free flight
        for j, tj in enumerate(times):
            hit = act & (t <= tj) & (t_next > tj)
            if hit.any():
                Rj = R[hit] + V[hit] * (tj - t[hit])[:, None]
                msd[j, hit] = np.sum(Rj * Rj, axis=1)
                vacf[j, hit] = np.sum(V[hit] * V0[hit], axis=1)
                T_obs[j] += m * np.sum(V[hit] * V[hit]) / (3 * N)
        done |= t_next > times[-1]
        act = ~done
        k = np.nonzero(act)[0]
        if k.size == 0:
            break
        R[k] += V[k] * (t_next[k] - t[k])[:, None]
        t[k] = t_next[k]
        # partner velocity with density |V - c| f_M(c): proposals from the
        # density (|V| + |c|) f_M(c) >= |V - c| f_M(c) (a mixture of f_M and
        # the speed-weighted f_M), accepted with |V - c| / (|V| + |c|)
        c = np.empty((k.size, 3))
        todo = np.arange(k.size)
        sd = math.sqrt(1.0 / mg)
        mean_c = sd * math.sqrt(8 / math.pi)
        while todo.size:
            vn = np.linalg.norm(V[k[todo]], axis=1)
            plain = rng.random(todo.size) < vn / (vn + mean_c)
            cc = rng.normal(0, sd, (todo.size, 3))
            # |c| with density ~ c^3 exp(-c^2 / 2 sd^2): c^2 / (2 sd^2) ~ Gamma(2)
            speed = sd * np.sqrt(2 * rng.gamma(2.0, 1.0, todo.size))
            dirs = rng.normal(0, 1, (todo.size, 3))
            dirs /= np.linalg.norm(dirs, axis=1)[:, None]
            cc = np.where(plain[:, None], cc, speed[:, None] * dirs)
            u = np.linalg.norm(V[k[todo]] - cc, axis=1)
            bound = vn + np.linalg.norm(cc, axis=1)
            ok = rng.random(todo.size) * bound < u
            c[todo[ok]] = cc[ok]
            todo = todo[~ok]
        u = V[k] - c
        un = np.linalg.norm(u, axis=1)
        # contact vector: cos(theta) = sqrt(U) about u-hat (density 2 mu on [0, 1])
        mu = np.sqrt(rng.random(k.size))
        ph = 2 * math.pi * rng.random(k.size)
        uh = u / un[:, None]
        a = np.where(np.abs(uh[:, 0:1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
        p1 = np.cross(uh, a)
        p1 /= np.linalg.norm(p1, axis=1)[:, None]
        p2 = np.cross(uh, p1)
        sn = np.sqrt(1 - mu * mu)
        e = mu[:, None] * uh + (sn * np.cos(ph))[:, None] * p1 + (sn * np.sin(ph))[:, None] * p2
        w2 = rng.normal(0, math.sqrt(1.0 / Ig), (k.size, 3))
        g = u - np.cross(e, s / 2 * W[k] + sg / 2 * w2)
        gn = np.sum(g * e, axis=1)[:, None] * e
        gt = g - gn
        D = alpha * gn + eta * gt
        V[k] -= D / m
        W[k] -= (s / (2 * I)) * np.cross(e, D)
        collisions += k.size
        t_next[k] = t[k] + rng.exponential(1.0, k.size) / (pref * mean_rel_speed(V[k]))
    T_end = m * np.mean(np.sum(V * V, axis=1)) / 3
    Tr_end = I * np.mean(np.sum(W * W, axis=1)) / 3
    return (msd.mean(axis=1), msd.std(axis=1) / math.sqrt(N), T_obs,
            collisions, T_end, Tr_end)


# ---- the extended model, re-implemented from docs/theory.md ---------------

def extended_tau(T_tr, T_rot, tau_v):
    m, s, q = TR["m"], TR["s"], TR["q"]
    pc = pair_constants(TR, GAS, EPS, BETA)
    s_ki, g2, eta = pc["s_ki"], pc["g2"], pc["eta"]
    kappa = math.pi / 3 * s / m * eta * GAS["n"] * s_ki ** 2 * g2
    nu = 4 * math.sqrt(2 * math.pi) / 3 * GAS["n"] * s_ki ** 2 * g2 * math.sqrt(T_tr / m + 1.0)
    gamma_w = nu * eta / (m * q)  # no cooling here: no xi/2
    w0 = math.sqrt(2 * T_rot / (q * m * s * s / 4))
    gamma = 1 / tau_v
    c = (gamma + gamma_w) / (kappa * w0)
    # p(c) by direct quadrature of the Maxwell average (not the C closed form)
    x = np.linspace(0, 12, 200001)
    f = 4 / math.sqrt(math.pi) * x ** 2 * np.exp(-x * x) * x * x / (c * c + x * x)
    p = float(np.sum((f[1:] + f[:-1]) / 2) * (x[1] - x[0]))
    tau = (1 - 2 * p / 3) / (gamma + 2 * gamma_w * p / 3)
    return tau, tau / (1 - 2 * p / 3), tau * (1 - p) / (1 - 2 * p / 3), p, kappa * w0 / gamma


def msd_exp(t, D, tau):
    return 6 * D * t - 6 * D * tau * (1 - math.exp(-t / tau))


def main():
    if "--hot" in sys.argv:
        # the heavy tracer's HCS temperatures of the cooling case (T_tr / T_gas
        # = 4677, T_rot / T_tr = 547), as a start that then relaxes: the
        # spinning regime of docs/validation.md, in a bath that stays put
        T_tr, T_rot = 4676.674, 2558496.6
        times = [2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0]
    else:
        T_tr, T_rot = steady_temperatures()
        times = [5.0, 20.0, 50.0, 100.0, 200.0, 400.0, 800.0]
    th = granmix("diffusion", request(T_tr, T_rot))
    tau_v = th["species"][1]["tau_v"]
    D_paper = th["species"][1]["D"]
    tau_ext, tau_par, tau_perp, p, spin = extended_tau(T_tr, T_rot, tau_v)
    T_m = T_tr / TR["m"]
    print("tracer start (%s):" % ("hot, spinning" if "--hot" in sys.argv else "the theory's balance") +
          " T_tr = %.6g, T_rot = %.6g (T_rot/T_tr = %.4g); "
          "tau_v = %.4g, D paper = %.5g, D extended = %.5g (p = %.4f, Omega0 tau_v = %.3g)"
          % (T_tr, T_rot, T_rot / T_tr, tau_v, D_paper, T_m * tau_ext, p, spin))
    req = request(T_tr, T_rot, times)
    req["simulation"] = {"particles": 2 * N_TR, "replicas": 8, "seed": SEED}
    sim = granmix("simulate", req)["simulation"]["species"][1]
    rng = np.random.default_rng(SEED)
    mc, mc_err, T_mc, coll, T_end, Tr_end = monte_carlo(T_tr, T_rot, times, rng)
    print("tracers: DSMC %d particles x 8 replicas; independent MC %d tracers, %d collisions; "
          "MC end temperatures T_tr = %.5g, T_rot = %.5g" % (sim["particles"], N_TR, coll, T_end,
                                                            Tr_end))
    print("| t | T_tr DSMC | T_tr MC | MSD DSMC | MSD independent MC | DSMC / MC - 1 | paper | extended |")
    print("|---|---|---|---|---|---|---|---|")
    for j, tj in enumerate(times):
        paper = msd_exp(tj, D_paper, tau_v)
        ext = (msd_exp(tj, T_m * tau_par, tau_par) + 2 * msd_exp(tj, T_m * tau_perp, tau_perp)) / 3
        dsmc, de = sim["msd"][j], sim["msd_err"][j]
        r = dsmc / mc[j] - 1
        re = math.hypot(de / dsmc, mc_err[j] / mc[j])
        print("| %g | %.4g | %.4g | %.5g ± %.2g | %.5g ± %.2g | %+.1f %% ± %.1f %% | %.5g | %.5g |" % (
            tj, sim["T_tr_series"][j], T_mc[j], dsmc, de, mc[j], mc_err[j], 100 * r, 100 * re, paper, ext))


if __name__ == "__main__":
    main()
