#!/usr/bin/python3
"""Reference cases for granmix, computed with reference.py (mpmath).

    /usr/bin/python3 tests/ref/cases.py > tests/ref/references.json

Each case holds a request in the contract's JSON format, the endpoint it is
sent to, the expected response numbers and the relative tolerance the
program must meet per field (atol: absolute tolerance where the expected
value is exactly zero).  Progress goes to stderr.
"""

import json
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from mpmath import mp, mpf  # noqa: E402

import reference as R  # noqa: E402

R_HCS = 1e-10     # HCS temperatures, cooling rates, tau_v, D and their series
R_MSD = 1e-12     # closed-form MSD
R_GIVEN = 1e-7    # non-stationary (ODE) series, requested tolerance 1e-10

T0 = time.time()


def log(msg):
    sys.stderr.write("[%7.1fs] %s\n" % (time.time() - T0, msg))
    sys.stderr.flush()


def fl(x):
    """mpf/None -> JSON float/None."""
    if x is None:
        return None
    v = float(x)
    if not math.isfinite(v):
        raise ValueError("non-finite reference value")
    return v


def logspace(a, b, n):
    with mp.workdps(30):
        la, lb = mp.log10(a), mp.log10(b)
        return [float(mpf(10) ** (la + (lb - la) * j / (n - 1))) for j in range(n)]


def times_of(spec):
    """The time grid a request's "times" denotes (exact doubles)."""
    if spec is None:
        return None
    if isinstance(spec, list):
        return [float(t) for t in spec]
    a, b, n = spec["from"], spec["to"], spec["points"]
    if spec.get("spacing", "linear") == "log":
        return logspace(a, b, n)
    with mp.workdps(30):
        return [float(mpf(a) + (mpf(b) - mpf(a)) * j / (n - 1)) for j in range(n)]


def sp(mass, diameter, density, inertia=None, **kw):
    d = {"mass": mass, "diameter": diameter, "density": density}
    if inertia is not None:
        d["inertia"] = inertia
    d.update(kw)
    return d


def request(species, eps, beta, times=None, **kw):
    r = {"species": species, "restitution": {"normal": eps, "tangential": beta}}
    if times is not None:
        r["times"] = times
    r.update(kw)
    return r


# --------------------------------------------------------------------------
# expected responses
# --------------------------------------------------------------------------

def expect_hcs(name, endpoint, req, extra_checks=None, solver="ode", dps=None):
    mix = R.Mixture(req)
    T1 = req["species"][0].get("T_tr")
    if dps is None:
        h = R.HCS(mix, T1=T1, solver=solver)
    else:
        with mp.workdps(dps):
            h = R.HCS(mix, T1=T1, solver=solver, dps=dps)
    times = times_of(req.get("times"))
    N = mix.N
    sps = []
    for k in range(N):
        s = {"T_tr": fl(h.Ttr[k]), "T_rot": fl(h.Trot[k]),
             "cooling_rate_tr": fl(h.xi_tr[k]), "cooling_rate_rot": fl(h.xi_rot[k]),
             "tau_v": fl(h.tauv[k]), "D": fl(h.D[k])}
        if endpoint == "msd":
            s["msd"] = [fl(h.msd(k, t)) for t in times]
        elif times is not None and endpoint == "temperatures":
            s["T_tr_series"] = [fl(h.T_tr_at(k, t)) for t in times]
            s["T_rot_series"] = (None if h.Trot[k] is None
                                 else [fl(h.T_rot_at(k, t)) for t in times])
        elif times is not None and endpoint == "diffusion":
            s["tau_v_series"] = [fl(h.tauv_at(k, t)) for t in times]
            s["D_series"] = [fl(h.D_at(k, t)) for t in times]
        sps.append(s)
    exp = {"species": sps, "cooling_rate": fl(h.xi), "tau0": fl(h.tau0)}
    if times is not None:
        exp["times"] = times
    if endpoint == "msd":
        exp["msd_total"] = [fl(h.msd_total(t)) for t in times]
    rtol = {f: R_HCS for f in ("T_tr", "T_rot", "cooling_rate_tr", "cooling_rate_rot",
                               "cooling_rate", "tau0", "tau_v", "D", "T_tr_series",
                               "T_rot_series", "tau_v_series", "D_series")}
    rtol.update({"msd": R_MSD, "msd_total": R_MSD, "times": 1e-14})
    case = {"name": name, "endpoint": endpoint, "request": req, "expected": exp,
            "rtol": rtol}
    if mix.no_cooling():
        # expected cooling rates are exactly 0: absolute tolerance on the
        # scale of the collision rates
        with mp.workdps(30):
            sc = max(1 / v for v in h.tauv)
        a = float(1e-12 * sc)
        case["atol"] = {"cooling_rate_tr": a, "cooling_rate_rot": a, "cooling_rate": a}
    log("%-34s N=%d residual=%s" % (name, N, mp.nstr(h.residual, 3)))
    if extra_checks:
        extra_checks(mix, h)
    return case


def expect_given(name, endpoints, req, dps=30):
    """One ODE solution serves several endpoints: returns a list of cases."""
    cases = []
    with mp.workdps(dps):
        mix = R.Mixture(req)
        g = R.GivenStart(mix)
        times = times_of(req.get("times"))
        N = mix.N
        states = [g.state(t) for t in times]
        base = []
        for k in range(N):
            base.append({"T_tr": fl(g.Ttr0[k]), "T_rot": fl(g.Trot0[k]),
                         "cooling_rate_tr": fl(g.xi_tr0[k]),
                         "cooling_rate_rot": fl(g.xi_rot0[k]),
                         "tau_v": fl(mix.tauv(k, g.Ttr0, g.Trot0)),
                         "D": fl(mix.D(k, g.Ttr0, g.Trot0))})
        for endpoint in endpoints:
            sps = []
            for k in range(N):
                s = dict(base[k])
                if endpoint == "temperatures":
                    s["T_tr_series"] = [fl(st[0][k]) for st in states]
                    s["T_rot_series"] = (None if not mix.rot[k]
                                         else [fl(st[1][k]) for st in states])
                elif endpoint == "diffusion":
                    s["tau_v_series"] = [fl(mix.tauv(k, st[0], st[1])) for st in states]
                    s["D_series"] = [fl(mix.D(k, st[0], st[1])) for st in states]
                elif endpoint == "msd":
                    vals = []
                    for t in times:
                        v, err = g.msd(k, t)
                        if v != 0 and abs(err / v) > mpf(10) ** (-(dps - 8)):
                            raise RuntimeError("%s: quadrature error %s" % (name, err))
                        vals.append(v)
                    s["_msd_mp"] = vals
                    s["msd"] = [fl(v) for v in vals]
                sps.append(s)
            exp = {"species": sps, "cooling_rate": None, "tau0": None, "times": times}
            if endpoint == "msd":
                n = mp.fsum(mix.n)
                exp["msd_total"] = [fl(mp.fsum(mix.n[k] * sps[k]["_msd_mp"][j]
                                               for k in range(N)) / n)
                                    for j in range(len(times))]
                for s in sps:
                    del s["_msd_mp"]
            rtol = {f: R_HCS for f in ("T_tr", "T_rot", "cooling_rate_tr",
                                       "cooling_rate_rot", "tau_v", "D")}
            rtol.update({f: R_GIVEN for f in ("T_tr_series", "T_rot_series",
                                              "tau_v_series", "D_series", "msd",
                                              "msd_total")})
            rtol["times"] = 1e-14
            cases.append({"name": "%s_%s" % (name, endpoint), "endpoint": endpoint,
                          "request": req, "expected": exp, "rtol": rtol})
            log("%-34s N=%d (ode)" % (cases[-1]["name"], N))
    return cases


# --------------------------------------------------------------------------
# the cases
# --------------------------------------------------------------------------

def build():
    mp.dps = R.DPS
    cases = []
    c13 = lambda m: float(m ** (1.0 / 3.0))  # noqa: E731

    # a. the paper's Fig. 1
    fig1_times = [0.0] + logspace(1e-9, 1e12, 25)
    fig1_species = [sp(1, 1.0, 0.001), sp(100, c13(100), 0.001), sp(500, c13(500), 0.001)]
    cases.append(expect_hcs("fig1_msd", "msd",
                            request(fig1_species, 0.5, 0.5, times=fig1_times)))
    cases.append(expect_hcs("fig1_temperatures_series", "temperatures",
                            request(fig1_species, 0.5, 0.5,
                                    times={"from": 1e-3, "to": 1e4, "points": 8,
                                           "spacing": "log"})))

    # b. the paper's Fig. 3: eps = beta = 0.9, m = 1, 10, 50, equal diameters, n = 0.14
    fig3_times = [0.0, 0.01, 0.1, 1.0, 10.0, 100.0, 1000.0, 1e4, 1e5, 1e6]
    for tag, ns in (("n_0.02_0.06_0.06", (0.02, 0.06, 0.06)),
                    ("n_0.06_0.06_0.02", (0.06, 0.06, 0.02)),
                    ("equimolar", (0.14 / 3, 0.14 / 3, 0.14 / 3))):
        spc = [sp(1, 1, ns[0]), sp(10, 1, ns[1]), sp(50, 1, ns[2])]
        cases.append(expect_hcs("fig3_" + tag, "msd",
                                request(spc, 0.9, 0.9, times=fig3_times)))

    # c. the paper's Fig. 4: four species, diffusion coefficients
    fig4_species = [sp(m, c13(m), 0.1) for m in (1, 2, 3, 4)]
    for eps in (0.1, 0.5, 0.9):
        cases.append(expect_hcs("fig4a_eps%g_beta0.5" % eps, "diffusion",
                                request(fig4_species, eps, 0.5)))
    for beta in (-0.9, 0.0, 0.9):
        cases.append(expect_hcs("fig4b_eps0.5_beta%g" % beta, "diffusion",
                                request(fig4_species, 0.5, beta)))

    # d. one species, checked against theta = h + sqrt(1 + h^2)
    def theta_check(eps, beta, q):
        def chk(mix, h):
            th = R.theta_one_component(eps, beta, q)
            got = h.Trot[0] / h.Ttr[0]
            rel = abs(got / th - 1)
            if rel > mpf(10) ** (-(R.DPS - 5)):
                raise RuntimeError("one-component theta mismatch: %s vs %s" % (got, th))
            log("    theta = %s  (closed form agrees to %s)" % (mp.nstr(th, 20),
                                                              mp.nstr(rel, 3)))
        return chk
    one_times = [0.0, 1e-6, 1.0, 100.0, 1e4, 1e8]
    for eps, beta in ((0.9, 0.5), (0.5, -0.5), (1, 0.5), (0.7, 1)):
        cases.append(expect_hcs("one_eps%g_beta%g" % (eps, beta), "msd",
                                request([sp(1, 1, 0.01, 0.4)], eps, beta, times=one_times),
                                extra_checks=theta_check(eps, beta, 0.4)))

    # e. perfectly smooth, three species
    cases.append(expect_hcs("smooth_beta-1", "msd",
                            request([sp(1, 1, 0.01), sp(2, 1.2, 0.02), sp(5, 1.5, 0.005)],
                                    0.8, -1, times=[0.0, 0.1, 10.0, 1e3, 1e6])))

    # f. nearly smooth: T_rot/T_tr ~ (1+beta)^-2
    for beta in (-0.999, -0.99999):
        cases.append(expect_hcs("nearly_smooth_beta%g" % beta, "temperatures",
                                request([sp(1, 1, 0.01), sp(4, 1.5, 0.01)], 0.8, beta)))

    # g. q = 0 and q = 2/3
    cases.append(expect_hcs("inertia_0_and_2/3", "diffusion",
                            request([sp(1, 1, 0.01, 0), sp(2, 1, 0.01, 2.0 / 3.0),
                                     sp(3, 1.3, 0.01, 0.4)], 0.7, 0.3)))
    cases.append(expect_hcs("inertia_0_host_rough_tracer", "temperatures",
                            request([sp(1, 1, 0.01, 0), sp(5, 2, 0, 0.4)], 0.7, 0.3)))

    # h. heavy rough tracer in a one-component host
    for mt, dt in ((1e3, 10), (1e6, 100)):
        cases.append(expect_hcs("heavy_tracer_m%g" % mt, "msd",
                                request([sp(1, 1, 0.01), sp(mt, dt, 0)], 0.9, 0.5,
                                        times=[0.0, 1e-3, 1.0, 1e3, 1e6])))

    # i. no cooling, and eps = 1 with partial roughness (still cools)
    nc_times = [0.0, 1e-10, 1e-3, 1.0, 1e3, 1e8]
    nc_species = [sp(1, 1, 0.01), sp(4, 1.4, 0.02)]
    cases.append(expect_hcs("nocool_eps1_beta1", "msd",
                            request(nc_species, 1, 1, times=nc_times)))
    cases.append(expect_hcs("nocool_eps1_beta-1", "msd",
                            request(nc_species, 1, -1, times=nc_times)))
    cases.append(expect_hcs("nocool_eps1_beta1_series", "diffusion",
                            request(nc_species, 1, 1, times=[0.0, 1.0, 1e6])))
    cases.append(expect_hcs("eps1_beta0.3_cools", "msd",
                            request(nc_species, 1, 0.3, times=nc_times)))

    # j. dilute pair correlation
    cases.append(expect_hcs("dilute_g2", "msd",
                            request([sp(1, 1, 0.05), sp(8, 2, 0.02)], 0.8, 0.2,
                                    times=[0.0, 0.5, 50.0, 5e4], pair_correlation="dilute")))

    # k. mass ratio 1 : 1e6, both species present (phi ~ 0.27)
    cases.append(expect_hcs("mass_ratio_1e6", "msd",
                            request([sp(1, 1, 0.001), sp(1e6, 8, 0.001)], 0.9, 0.5,
                                    times=[0.0, 1e-6, 1.0, 1e3, 1e6, 1e9])))

    # l. series: temperatures and diffusion with times; a non-unit T_1^tr scale
    l_species = [sp(1, 1, 0.05, T_tr=2.5), sp(3, 1.2, 0.03, 0.5)]
    cases.append(expect_hcs("series_temperatures_T1_2.5", "temperatures",
                            request(l_species, 0.6, 0.4,
                                    times=[0.0, 0.3, 3.0, 30.0, 3e3, 3e6])))
    cases.append(expect_hcs("series_diffusion_linear", "diffusion",
                            request(l_species, 0.6, 0.4,
                                    times={"from": 0, "to": 100, "points": 6,
                                           "spacing": "linear"})))
    cases.append(expect_hcs("series_diffusion_explicit", "diffusion",
                            request(l_species, 0.6, 0.4, times=[0.0, 1e-2, 1.0, 1e2, 1e4])))

    # m. given (non-stationary) starts
    g_times = [0.01, 0.1, 1.0, 10.0, 100.0, 1000.0]
    cases += expect_given(
        "given_2sp", ("temperatures", "msd", "diffusion"),
        request([sp(1, 1, 0.02, T_tr=1, T_rot=2), sp(3, 1.5, 0.01, T_tr=5, T_rot=0.5)],
                0.7, 0.7, times=g_times, start="given", tolerance=1e-10))
    cases += expect_given(
        "given_1sp", ("temperatures", "msd"),
        request([sp(1, 1, 0.05, T_tr=1, T_rot=3)], 0.8, 0.4, times=g_times,
                start="given", tolerance=1e-10))
    cases += expect_given(
        "given_smooth_2sp", ("msd",),
        request([sp(1, 1, 0.02, T_tr=2), sp(2, 1, 0.02, T_tr=0.5)], 0.9, -1,
                times=[0.01, 1.0, 100.0, 1000.0], start="given", tolerance=1e-10))
    cases += hard_cases()
    return cases


def hard_cases():
    """Ill-conditioned and extreme HCS problems (solved by continuation at
    50 to 90 digits, reference.hcs_ptc): near-elastic nearly smooth
    particles, no cooling without rotation, tiny moments of inertia, scales
    across the double range, a heavy rough tracer, an equilibrium given
    start over a long time span."""
    cases = []
    b2 = [sp(1, 1, 0.01), sp(10, 2, 0.005, 0.3)]
    long_times = [0.0, 1.0, 1e3, 1e6, 1e9, 1e12]
    for eps, beta in ((1, -0.999999997), (0.999999999, -0.9999999), (1, -0.9999999),
                      (1, -0.999999999), (0.999999, -0.999999999), (0.999999, -0.9999999997),
                      (0.999999, -0.9999999999)):
        cases.append(expect_hcs("hard_b2_eps%.10g_beta%.10g" % (eps, beta), "msd",
                                request(b2, eps, beta, times=long_times), solver="ptc", dps=50))
    # no cooling without rotation: q = 0 and eps = 1, any beta
    cases.append(expect_hcs("hard_q0_eps1_beta0.3", "msd",
                            request([sp(1, 1, 0.01, 0)], 1, 0.3, times=[0.0, 1.0, 1e6]),
                            solver="ptc"))
    cases.append(expect_hcs("hard_two_q0_eps1_beta0.3", "diffusion",
                            request([sp(1, 1, 0.01, 0), sp(3, 1.5, 0.02, 0)], 1, 0.3,
                                    times=[0.0, 1.0, 1e6]), solver="ptc"))
    # tiny moments of inertia: rates of order q, no cancellation allowed
    for q in (1e-20, 1e-30):
        cases.append(expect_hcs("hard_q%g_and_0.4_eps0.5_beta1" % q, "msd",
                                request([sp(1, 1, 0.01, q), sp(1, 1, 0.01, 0.4)], 0.5, 1,
                                        times=[0.0, 1.0, 1e6, 1e21, 1e31]),
                                solver="ptc", dps=50 + int(-math.log10(q)) * 2))
    cases.append(expect_hcs("hard_one_q1e-20_eps1_beta0.5", "temperatures",
                            request([sp(1, 1, 0.01, 1e-20)], 1, 0.5), solver="ptc", dps=90))
    cases.append(expect_hcs("hard_one_q1e-20_eps1_beta1", "temperatures",
                            request([sp(1, 1, 0.01, 1e-20)], 1, 1), solver="ptc", dps=90))
    # scales across the double range
    cases.append(expect_hcs("hard_diameter_1e-100", "msd",
                            request([sp(1, 1e-100, 0.01)], 0.9, 0.5, times=[1.0, 1e100]),
                            solver="ptc"))
    cases.append(expect_hcs("hard_density_1e-155", "msd",
                            request([sp(1, 1, 1e-155)], 0.9, 0.5, times=[1e-6, 1.0, 1e6]),
                            solver="ptc"))
    for T in (1e-220, 1e220):
        cases.append(expect_hcs("hard_T_tr_%g" % T, "temperatures",
                                request([sp(1, 1, 0.01, T_tr=T)], 0.9, 0.5), solver="ptc"))
    # heavy rough tracer, nearly elastic
    cases.append(expect_hcs("hard_tracer_m400", "msd",
                            request([sp(1, 1, 0.01), sp(400, 7.368062997280773, 0, 0.4)],
                                    0.99, 1, times=[0.0, 1.0, 1e4, 1e8]), solver="ptc"))
    # a given start at equilibrium (eps = beta = 1, one temperature): no cooling
    cases += expect_given_stationary(
        "hard_b2_given_eps1_beta1", ("msd", "temperatures", "diffusion"),
        request([sp(1, 1, 0.01, T_tr=1, T_rot=1), sp(10, 2, 0.005, 0.3, T_tr=1, T_rot=1)],
                1, 1, times=[1.0, 1e6, 1e7, 1e12], start="given", tolerance=1e-10))
    # the same mixture started away from equilibrium: it relaxes (rate ~ 0.05)
    # and then stays; t = 2000 is well inside the stationary stretch
    cases += expect_given(
        "hard_b2_given_eps1_beta1_relaxing", ("msd", "temperatures"),
        request([sp(1, 1, 0.01, T_tr=1, T_rot=2), sp(10, 2, 0.005, 0.3, T_tr=3, T_rot=1)],
                1, 1, times=[1.0, 100.0, 2000.0], start="given", tolerance=1e-10))
    # given starts of nearly smooth, nearly elastic mixtures (the ODE path's estimate)
    for eps, beta, Tr in ((1, -0.999999, 1e-6), (0.999999, -0.9999, 1.0)):
        cases += expect_given(
            "hard_b2_given_eps%.10g_beta%.10g" % (eps, beta), ("temperatures", "msd"),
            request([sp(1, 1, 0.01, T_tr=1, T_rot=Tr), sp(10, 2, 0.005, 0.3, T_tr=2, T_rot=Tr)],
                    eps, beta, times=[1.0, 30.0, 300.0], start="given", tolerance=1e-10))
    return cases


def expect_given_stationary(name, endpoints, req):
    """A given start at equilibrium of a mixture that conserves energy: the
    temperatures stay, and the MSD is the no-cooling closed form.  Checked
    against the ODE path (reference.GivenStart) up to t = 100 first."""
    mix = R.Mixture(req)
    T = mix.T_tr_given[0]
    if not mix.no_cooling() or any(v != T for v in mix.T_tr_given) or \
            any(mix.T_rot_given[k] != T for k in mix.rot_index):
        raise RuntimeError("%s: not an equilibrium start" % name)
    h = R.HCS(mix, T1=T)
    with mp.workdps(30):
        g = R.GivenStart(mix)
        Ttr, Trot, _ = g.state(100)
        drift = max(abs(v / T - 1) for v in Ttr + [Trot[k] for k in mix.rot_index])
        if drift > mpf(10) ** -25:
            raise RuntimeError("%s: the ODE path drifts from the start (%s)" % (name, drift))
    times = times_of(req.get("times"))
    cases = []
    with mp.workdps(30):
        sc = max(1 / v for v in h.tauv)
    a = float(1e-12 * sc)
    for endpoint in endpoints:
        sps = []
        for k in range(mix.N):
            s = {"T_tr": fl(h.Ttr[k]), "T_rot": fl(h.Trot[k]), "cooling_rate_tr": 0.0,
                 "cooling_rate_rot": None if h.Trot[k] is None else 0.0,
                 "tau_v": fl(h.tauv[k]), "D": fl(h.D[k])}
            if endpoint == "temperatures":
                s["T_tr_series"] = [fl(h.Ttr[k])] * len(times)
                s["T_rot_series"] = None if h.Trot[k] is None else [fl(h.Trot[k])] * len(times)
            elif endpoint == "diffusion":
                s["tau_v_series"] = [fl(h.tauv[k])] * len(times)
                s["D_series"] = [fl(h.D[k])] * len(times)
            else:
                s["msd"] = [fl(h.msd(k, t)) for t in times]
            sps.append(s)
        exp = {"species": sps, "cooling_rate": None, "tau0": None, "times": times}
        if endpoint == "msd":
            exp["msd_total"] = [fl(h.msd_total(t)) for t in times]
        rtol = {f: R_HCS for f in ("T_tr", "T_rot", "tau_v", "D", "T_tr_series",
                                   "T_rot_series", "tau_v_series", "D_series")}
        rtol.update({"msd": R_MSD, "msd_total": R_MSD, "times": 1e-14})
        cases.append({"name": "%s_%s" % (name, endpoint), "endpoint": endpoint, "request": req,
                      "expected": exp, "rtol": rtol,
                      "atol": {"cooling_rate_tr": a, "cooling_rate_rot": a}})
        log("%-34s N=%d (stationary given start)" % (cases[-1]["name"], mix.N))
    return cases


def main():
    cases = build()
    out = {"description": "granmix reference values (mpmath, tests/ref/reference.py); "
                          "regenerate with /usr/bin/python3 tests/ref/cases.py",
           "mpmath": __import__("mpmath").__version__,
           "cases": cases}
    json.dump(out, sys.stdout, indent=1)
    sys.stdout.write("\n")
    log("%d cases" % len(cases))


if __name__ == "__main__":
    main()
