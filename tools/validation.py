#!/usr/bin/env python3
"""Theory against simulation: docs/validation.md.

    python3 tools/validation.py BIN_DIR OUTPUT.md [--quick]

Runs `granmix temperatures` and `granmix simulate` (the theory of /v1/msd
beside a DSMC of the same mixture) on the paper's mixtures and on hard
cases, and writes a markdown report: temperature ratios, cooling, MSD and
diffusion coefficients, each simulated value with its standard error over
independent replicas, and the deviation from the theory.  `make validation`
runs it.  --quick divides the particle counts by 10 (a smoke test).

Diffusion coefficients are measured, not inferred: D_k(0) is the
Green-Kubo integral of the simulated velocity autocorrelation,
    D_k(0) = 1/3 int_0^inf <v(0).v(t)> dt.
In the theory's model of the memory (the kernel of eq. R2),
<v(0).v(t)> = (3 T_k(0)/m_k) exp(-tau_k(t)/tau_v,k(0)) sqrt(T_k(t)/T_k(0)),
whose integral is exactly 3 T_k(0) tau_v,k(0)/m_k = 3 D_k(0) (eqs. dtau,
diffk), so this compares like with like.  It is done for starts in the HCS
only (from another start D(0) is not what the integral measures).  The
integral is cut where the autocorrelation has fallen below 0.5 % of its
start (no theory is used to choose the cut); its error bar adds the
standard errors of the points it uses as if they were fully correlated (an
upper bound).
"""
import json
import math
import os
import resource
import subprocess
import sys
import time

BIN = sys.argv[1] if len(sys.argv) > 1 else "bin"
OUT = sys.argv[2] if len(sys.argv) > 2 else "docs/validation.md"
QUICK = "--quick" in sys.argv


def granmix(endpoint, request):
    """Runs bin/granmix ENDPOINT on request; returns (response, wall seconds,
    CPU seconds of the child)."""
    t0 = time.time()
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    # "kinetic_iterate": "always" costs about a second per species, more on
    # a loaded machine: past the command's default budget of 10 s
    budget = ["--compute-seconds", "300"] if endpoint != "simulate" else []
    p = subprocess.run([os.path.join(BIN, "granmix")] + budget + [endpoint],
                       input=json.dumps(request), capture_output=True, text=True)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    dt = time.time() - t0
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    if p.returncode != 0:
        raise SystemExit("granmix %s failed: %s %s" % (endpoint, p.stdout[:600], p.stderr[:600]))
    return json.loads(p.stdout), dt, cpu


def sp(name, m, s, n, **kw):
    d = {"name": name, "mass": m, "diameter": s, "density": n}
    d.update(kw)
    return d


def cube_root(x):
    return x ** (1.0 / 3.0)


# Each case: the mixture request (no times), the simulation size, the time
# span (in units of tau0, or absolute when the gas does not cool) and the
# width of the dense window for the autocorrelation (in units of the
# largest tau_v).
CASES = [
    dict(key="fig1", title="Fig. 1: ternary, m = 1, 100, 500, sigma = m^(1/3), n_k = 0.001, "
                           "eps = beta = 0.5 (phi = 0.31)",
         request={"species": [sp("m1", 1, 1, 0.001), sp("m100", 100, cube_root(100), 0.001),
                              sp("m500", 500, cube_root(500), 0.001)],
                  "restitution": {"normal": 0.5, "tangential": 0.5}},
         particles=60000, replicas=8, t_max=10000, window=12),
    dict(key="fig2", title="Fig. 2: the Fig. 1 mixture at eps = 0.5, beta = -0.5 (MSD at "
                           "t = 10000 against beta)",
         request={"species": [sp("m1", 1, 1, 0.001), sp("m100", 100, cube_root(100), 0.001),
                              sp("m500", 500, cube_root(500), 0.001)],
                  "restitution": {"normal": 0.5, "tangential": -0.5}},
         particles=60000, replicas=8, t_max=10000, window=12),
    dict(key="fig2b", title="Fig. 2: the Fig. 1 mixture at eps = 0.5, beta = 0.9",
         request={"species": [sp("m1", 1, 1, 0.001), sp("m100", 100, cube_root(100), 0.001),
                              sp("m500", 500, cube_root(500), 0.001)],
                  "restitution": {"normal": 0.5, "tangential": 0.9}},
         particles=60000, replicas=8, t_max=10000, window=12),
    dict(key="fig3", title="Fig. 3: ternary, m = 1, 10, 50, sigma = 1, n = 0.14, "
                           "eps = beta = 0.9 (phi = 0.073)",
         request={"species": [sp("m1", 1, 1, 0.14 / 3), sp("m10", 10, 1, 0.14 / 3),
                              sp("m50", 50, 1, 0.14 / 3)],
                  "restitution": {"normal": 0.9, "tangential": 0.9}},
         particles=60000, replicas=8, t_max=20 * 65.0, window=12),
    dict(key="fig4", title="Fig. 4: four species, m = 1..4, sigma = m^(1/3), n_k = 0.1, "
                           "eps = 0.9, beta = 0.5 (phi = 0.52, past the fluid range)",
         request={"species": [sp("m%d" % k, k, cube_root(k), 0.1) for k in (1, 2, 3, 4)],
                  "restitution": {"normal": 0.9, "tangential": 0.5}},
         particles=40000, replicas=8, t_max=20 * 0.69, window=12),
    dict(key="new", title="Not in the paper: binary, m = 1, 3, sigma = 1, 1.4, n = 0.02, 0.01, "
                          "eps = 0.9, beta = 0.7",
         request={"species": [sp("a", 1, 1, 0.02), sp("b", 3, 1.4, 0.01)],
                  "restitution": {"normal": 0.9, "tangential": 0.7}},
         particles=60000, replicas=8, t_max=20 * 69.5, window=12),
    dict(key="elastic", title="Hard: elastic, perfectly rough (eps = beta = 1), one species: "
                              "no cooling, energy conserved",
         request={"species": [sp("gas", 1, 1, 0.01)],
                  "restitution": {"normal": 1, "tangential": 1}},
         particles=60000, replicas=8, t_max=2000.0, window=12),
    dict(key="smooth-elastic", title="Check against a known result: elastic smooth hard spheres, "
                                     "dilute (g2 = 1): the exact D is about 2 % above the "
                                     "first Chapman-Enskog value, which is the theory's here",
         request={"species": [sp("gas", 1, 1, 0.01)], "pair_correlation": "dilute",
                  "restitution": {"normal": 1, "tangential": -1}},
         particles=60000, replicas=16, t_max=400.0, window=12),
    dict(key="smooth", title="Hard: smooth (beta = -1) binary with a q = 0 species, eps = 0.8",
         request={"species": [sp("a", 1, 1, 0.01), sp("b", 5, 1.5, 0.005, inertia=0)],
                  "restitution": {"normal": 0.8, "tangential": -1}},
         particles=60000, replicas=8, t_max=20 * 80.0, window=12),
    dict(key="qzero", title="Hard: rough binary in which one species has q = 0, eps = 0.8, "
                            "beta = 0.5",
         request={"species": [sp("a", 1, 1, 0.01), sp("b", 5, 1.5, 0.005, inertia=0)],
                  "restitution": {"normal": 0.8, "tangential": 0.5}},
         particles=60000, replicas=8, t_max=20 * 80.0, window=12),
    dict(key="nearsmooth", title="Hard: nearly smooth, beta = -0.9, eps = 0.9, one species "
                                 "(T_rot/T_tr = 53 in the HCS)",
         request={"species": [sp("gas", 1, 1, 0.01)],
                  "restitution": {"normal": 0.9, "tangential": -0.9}},
         particles=40000, replicas=8, t_max=10 * 606.0, window=12),
    dict(key="eps1", title="Hard: eps = 1, beta = 0 (cools through the tangential loss only)",
         request={"species": [sp("gas", 1, 1, 0.01)],
                  "restitution": {"normal": 1, "tangential": 0}},
         particles=40000, replicas=8, t_max=None, window=12),
    dict(key="tracer", title="Hard: a heavy rough tracer (n = 0, m = 10, sigma = 2) in a gas "
                             "at eps = 0.9, beta = 0.5",
         request={"species": [sp("gas", 1, 1, 0.01), sp("tracer", 10, 2, 0)],
                  "restitution": {"normal": 0.9, "tangential": 0.5}},
         # a tracer's own collisions count in the warm-up: 3000 per host particle
         # is about 9 relaxation times for the heavy one, short of its HCS
         # (docs/theory.md 6.11); 12000 is about 36
         particles=40000, replicas=8, t_max=10 * 180.0, window=12, warmup=12000),
    dict(key="tracer100", title="Hard: a very heavy rough tracer (n = 0, m = 100, sigma = 2): "
                                "T_tr/T_gas = 4.7e3 and T_rot/T_tr = 550 in the theory's HCS",
         request={"species": [sp("gas", 1, 1, 0.01), sp("tracer", 100, 2, 0)],
                  "restitution": {"normal": 0.9, "tangential": 0.5}},
         particles=40000, replicas=8, t_max=10 * 180.0, window=12, warmup=12000),
    dict(key="hostelastic", title="Hard: a host that does not cool (elastic, perfectly rough "
                                  "among itself) and a heavy rough tracer (m = 100, sigma = 2, "
                                  "n = 0) whose pair with it is inelastic (eps = 0.9, beta = "
                                  "0.5): xi = 0, the tracer at its steady state",
         request={"species": [sp("gas", 1, 1, 0.01), sp("tracer", 100, 2, 0)],
                  "restitution": {"normal": 1, "tangential": 1,
                                  "pairs": [{"species": ["gas", "tracer"], "normal": 0.9,
                                             "tangential": 0.5}]}},
         particles=40000, replicas=8, t_max=8000.0, window=12, warmup=3000),
    dict(key="given", title="Hard: start far from the HCS (\"given\": T_tr = 1, 10; T_rot = 5, "
                            "0.1), binary m = 1, 4, eps = 0.8, beta = 0.3",
         request={"species": [sp("a", 1, 1, 0.01, T_tr=1, T_rot=5),
                              sp("b", 4, 1.5, 0.005, T_tr=10, T_rot=0.1)],
                  "restitution": {"normal": 0.8, "tangential": 0.3}, "start": "given"},
         particles=60000, replicas=8, t_max=500.0, window=12),
]


def grid(t_min, t_max, per_decade=40):
    """0, then log spacing from t_min to t_max: every memory time of the
    mixture is resolved by the trapezoid rule of the Green-Kubo integral."""
    n = max(2, int(math.ceil(per_decade * math.log10(t_max / t_min))))
    return [0.0] + [t_min * (t_max / t_min) ** (j / n) for j in range(n + 1)]


def nearest(times, t):
    return min(range(len(times)), key=lambda j: abs(math.log((times[j] + 1e-300) / t)))


def diffusion_from_vacf(times, vacf, vacf_err):
    """D = 1/3 int vacf dt by the trapezoid rule, cut where vacf first falls
    below 0.5 % of vacf(0) -- unless the memory oscillates (a later value
    below zero by more than 3 of its errors: an orbiting tracer, whose
    negative lobe the cut would leave out), then over the whole run.
    Returns (D, err) or (None, None)."""
    c0 = vacf[0]
    cut = None
    for j in range(1, len(times)):
        if vacf[j] < 0.005 * c0:
            cut = j
            break
    if cut is None:
        return None, None
    if any(v < -3 * abs(e or 0) and v < 0 for v, e in zip(vacf[cut:], vacf_err[cut:], strict=True)):
        cut = len(times) - 1
    D = err = 0.0
    for j in range(1, cut + 1):
        w = 0.5 * (times[j] - times[j - 1])
        D += w * (vacf[j - 1] + vacf[j])
        err += w * (abs(vacf_err[j - 1] or 0) + abs(vacf_err[j] or 0))
    return D / 3.0, err / 3.0


def ratio_err(a, ea, b, eb):
    """a/b with the propagated error (correlations ignored)."""
    r = a / b
    return r, abs(r) * math.sqrt((ea / a) ** 2 + (eb / b) ** 2) if ea is not None and eb is not None else None


class Report:
    def __init__(self):
        self.rows = []      # (case, quantity, theory, sim, err, model)
        self.expected = {}  # (case, model) -> meta.model.expected_deviation
        # case -> {"start": (closure, default, always), "own": (...)}: the
        # largest temperature-ratio deviations of the extended model with
        # "kinetic_iterate" never, the default (light_species) and always
        # (docs/theory.md 6.12-6.13)
        self.iterate = {}

    def add(self, case, what, theory, sim, err, model="paper"):
        self.rows.append((case, what, theory, sim, err, model))


def fmt(x):
    if x is None:
        return "n/a"
    if x == 0:
        return "0"
    a = abs(x)
    if 1e-3 <= a < 1e5:
        return "%.4g" % x
    return "%.3e" % x


def dev(theory, sim, err):
    if theory is None or sim is None or theory == 0:
        return "n/a", "n/a", None
    d = sim / theory - 1
    e = err / abs(theory) if err is not None else None
    sig = "%.1f" % (abs(d) / e) if e else "n/a"
    return "%+.1f %%" % (100 * d), sig, d


def run_case(case, report, lines, perf):
    req = dict(case["request"])
    # the theory first, for tau0 and tau_v (to lay out the time grid only)
    probe, _, _ = granmix("diffusion", req)
    tau0 = probe["tau0"]
    tau_v = max(s["tau_v"] for s in probe["species"])
    tau_v_min = min(s["tau_v"] for s in probe["species"])
    if case["key"] == "given":
        tau0 = None
    t_max = case["t_max"]
    if t_max is None:
        t_max = 20 * tau0
    t_dense = min(case["window"] * tau_v, t_max)
    times = grid(tau_v_min / 50, t_max)
    req["times"] = times
    particles = case["particles"] // (10 if QUICK else 1)
    req_sim = dict(req)
    req_sim["simulation"] = {"particles": particles, "replicas": case["replicas"], "seed": 1}
    d, seconds, cpu = granmix("simulate", req_sim)
    temps, _, _ = granmix("temperatures", req)
    req_ext = dict(req)
    req_ext["model"] = "extended"
    ext, _, _ = granmix("msd", req_ext)
    # the kinetic iterate, where the extended HCS is a mixture of
    # Maxwellians: the closure alone, the default (light species among
    # heavies), on every species (docs/theory.md 6.12-6.13)
    ext_it = None
    if (ext["meta"]["hcs"] or {}).get("closure") in ("lognormal_mixture", "coupled_mixture"):
        ext_never, _, _ = granmix("msd", dict(req_ext, kinetic_iterate="never"))
        ext_always, _, _ = granmix("msd", dict(req_ext, kinetic_iterate="always"))
        ext_it = (ext_never, ext, ext_always)
        report.iterate[case["key"]] = {"start": iterate_devs(req, sim_last(d), ext_it)}
    report.expected[(case["key"], "paper")] = d["meta"]["model"]["expected_deviation"]
    report.expected[(case["key"], "extended")] = ext["meta"]["model"]["expected_deviation"]
    sim = d["simulation"]
    threads = min(case["replicas"], os.cpu_count() or 1)
    perf.append((case["key"], sim["collisions"], seconds, cpu, threads, sim["particles"]))

    names = [s["name"] for s in d["species"]]
    n = len(names)
    last = len(times) - 1
    lines.append("### %s\n" % case["title"])
    lines.append("%d particles x %d replicas, %.3g collisions; phi = %.3g; tau0 = %s; "
                 "t up to %s.\n" % (sim["particles"], sim["replicas"], sim["collisions"],
                                    d["meta"]["packing_fraction"], fmt(d["tau0"]), fmt(t_max)))
    if d["meta"]["warnings"]:
        lines.append("Theory warnings: " + "; ".join(d["meta"]["warnings"]) + "\n")
    lines.append("| quantity | paper | extended | simulation | deviation (paper) | "
                 "deviation (extended) | deviation / error (paper) |")
    lines.append("|---|---|---|---|---|---|---|")

    def row(what, theory, simv, err, kind, theory_ext=None):
        if theory_ext is None:
            theory_ext = theory  # the models share what the extended one leaves as it is
        a, b, dd = dev(theory, simv, err)
        ae, _, dde = dev(theory_ext, simv, err)
        lines.append("| %s | %s | %s | %s ± %s | %s | %s | %s |" % (
            what, fmt(theory), fmt(theory_ext), fmt(simv), fmt(err), a, ae, b))
        if dd is not None:
            report.add(case["key"], kind, theory, simv, err)
        if dde is not None:
            report.add(case["key"], kind, theory_ext, simv, err, "extended")

    hosts = [k for k in range(n) if d["species"][k] and case["request"]["species"][k]["density"] > 0]
    ref = hosts[0]
    sim_sp = sim["species"]
    th_T = temps["species"]
    # the extended model's own HCS (non-Maxwellian temperatures, constant
    # ratios and Haff's law at its own tau0); from a given start its
    # temperatures are the paper's
    ex_T = ext["species"] if case["request"].get("start", "hcs") == "hcs" else None
    for j in (nearest(times, t_max / 100) if t_max / 100 > times[1] else 1, last):
        tj = times[j]
        # cooling of the first species
        haff_ext = None
        if ex_T is not None:
            haff_ext = (1 + tj / ext["tau0"]) ** -2 if ext["tau0"] else 1.0
        row("T_tr[%s](t = %s) / T_tr(0)" % (names[ref], fmt(tj)),
            th_T[ref]["T_tr_series"][j] / th_T[ref]["T_tr"],
            sim_sp[ref]["T_tr_series"][j] / sim_sp[ref]["T_tr_series"][0],
            sim_sp[ref]["T_tr_series_err"][j] and
            sim_sp[ref]["T_tr_series_err"][j] / sim_sp[ref]["T_tr_series"][0], "cooling", haff_ext)
        for k in range(n):
            if k != ref:
                r, e = ratio_err(sim_sp[k]["T_tr_series"][j], sim_sp[k]["T_tr_series_err"][j],
                                 sim_sp[ref]["T_tr_series"][j], sim_sp[ref]["T_tr_series_err"][j])
                row("T_tr[%s] / T_tr[%s] (t = %s)" % (names[k], names[ref], fmt(tj)),
                    th_T[k]["T_tr_series"][j] / th_T[ref]["T_tr_series"][j], r, e, "ratio",
                    ex_T and ex_T[k]["T_tr"] / ex_T[ref]["T_tr"])
            if sim_sp[k]["T_rot_series"] is not None:
                r, e = ratio_err(sim_sp[k]["T_rot_series"][j], sim_sp[k]["T_rot_series_err"][j],
                                 sim_sp[k]["T_tr_series"][j], sim_sp[k]["T_tr_series_err"][j])
                row("T_rot / T_tr [%s] (t = %s)" % (names[k], fmt(tj)),
                    th_T[k]["T_rot_series"][j] / th_T[k]["T_tr_series"][j], r, e, "ratio",
                    ex_T and ex_T[k]["T_rot"] / ex_T[k]["T_tr"])
    # the shape of the distributions at the last time: the extended model's
    # cumulants (null where its cumulant theory is out of range) against
    # the simulation's (docs/theory.md 6); the paper's are all 0
    for k in range(n):
        cs = sim_sp[k]["cumulants"]
        ce = ex_T[k].get("cumulants") if ex_T is not None else None
        for q in ("a20", "a02", "a11", "b"):
            if cs[q][last] is None:
                continue
            th = ce.get(q) if ce is not None else None
            lines.append("| %s[%s] (t = %s) | 0 | %s | %s ± %s | | | |" % (
                q, names[k], fmt(times[last]), fmt(th) if q != "b" or th is not None else "n/a (0)",
                fmt(cs[q][last]), fmt(cs[q + "_err"][last])))
        # the exponent of the spin's power-law tail (docs/theory.md 6.8): the
        # extended model's diagnosis of where its cumulant theory holds
        mu = ex_T[k].get("spin_tail_exponent") if ex_T is not None else None
        if mu is not None:
            lines.append("| spin tail exponent mu[%s] | n/a | %s | n/a | | | |" % (names[k], fmt(mu)))
    # MSD at a few times
    picks = sorted(set([nearest(times, t) for t in (t_dense / 4, t_dense, t_max / 10, t_max)
                        if t > 0]))
    for k in range(n):
        for j in picks:
            row("MSD[%s](t = %s)" % (names[k], fmt(times[j])), d["species"][k]["msd"][j],
                sim_sp[k]["msd"][j], sim_sp[k]["msd_err"][j], "msd", ext["species"][k]["msd"][j])
    # D from the autocorrelation (HCS starts)
    for k in range(n if case["request"].get("start", "hcs") == "hcs" else 0):
        Dk, ek = diffusion_from_vacf(times, sim_sp[k]["vacf"], sim_sp[k]["vacf_err"])
        if Dk is None:
            lines.append("| D[%s] (Green-Kubo) | %s | %s | n/a: memory longer than the run "
                         "| | | |" % (names[k], fmt(d["species"][k]["D"]),
                                      fmt(ext["species"][k]["D"])))
        else:
            row("D[%s] (Green-Kubo)" % names[k], d["species"][k]["D"], Dk, ek, "D",
                ext["species"][k]["D"])
    if case["request"].get("start", "hcs") == "hcs":
        warm_rows(case, req, d, ext, times, picks, report, lines, perf, ext_it)
    if case["key"] == "elastic":
        E = [sum(sim["species"][k]["particles"] * (s["T_tr_series"][j] + s["T_rot_series"][j])
                 for k, s in enumerate(sim_sp)) for j in range(len(times))]
        worst = max(abs(e / E[0] - 1) for e in E)
        lines.append("\nEnergy (translational + rotational, summed over particles and "
                     "replica means) stays at its start to %.1e relative over %.3g "
                     "collisions." % (worst, sim["collisions"]))
        report.energy = worst
    lines.append("")


# Collisions per host particle of the warm-up (tracer cases: more, since the
# tracers' own collisions are counted too) and its replicas (half).
WARMUP = 300


def sim_last(d):
    """Per species (T_tr, T_rot or None) of a simulation at its last time."""
    out = []
    for s in d["simulation"]["species"]:
        rot = s["T_rot_series"][-1] if s["T_rot_series"] is not None else None
        out.append((s["T_tr_series"][-1], rot))
    return out


def iterate_devs(req, sim_T, answers):
    """The largest |simulation / model - 1| of the temperature ratios
    (T_tr against the first host's, T_rot/T_tr) for each answer."""
    ref = next(i for i, s in enumerate(req["species"]) if s["density"] > 0)
    worst = [0.0] * len(answers)
    for k, (T, R) in enumerate(sim_T):
        for m, th in enumerate(answers):
            sp = th["species"]
            if k != ref:
                worst[m] = max(worst[m],
                               abs(T / sim_T[ref][0] / (sp[k]["T_tr"] / sp[ref]["T_tr"]) - 1))
            if R is not None and sp[k]["T_rot"] is not None:
                worst[m] = max(worst[m], abs(R / T / (sp[k]["T_rot"] / sp[k]["T_tr"]) - 1))
    return tuple(worst)


def warm_rows(case, req, d, ext, times, picks, report, lines, perf, ext_it=None):
    """The same mixture observed from the simulation's own cooling state:
    simulate with a warm-up, then the MSD, D and ratio deviations of both
    models (model keys "paper-w", "extended-w")."""
    warm = case.get("warmup", WARMUP)
    req_w = dict(req)
    particles = case["particles"] // (10 if QUICK else 1)
    replicas = max(2, case["replicas"] // 2)
    req_w["simulation"] = {"particles": particles, "replicas": replicas, "seed": 2,
                           "warmup": warm}
    dw, seconds, cpu = granmix("simulate", req_w)
    sim = dw["simulation"]
    perf.append((case["key"] + " (warm-up)", sim["collisions"], seconds, cpu,
                 min(replicas, os.cpu_count() or 1), sim["particles"]))
    sp_w = sim["species"]
    if ext_it is not None:
        report.iterate[case["key"]]["own"] = iterate_devs(req, sim_last(dw), ext_it)
    names = [s["name"] for s in dw["species"]]
    n = len(names)
    last = len(times) - 1
    cells = []
    for k in range(n):
        for j in picks:
            for model, th in (("paper-w", d), ("extended-w", ext)):
                report.add(case["key"], "msd", th["species"][k]["msd"][j], sp_w[k]["msd"][j],
                           sp_w[k]["msd_err"][j], model)
        Dk, ek = diffusion_from_vacf(times, sp_w[k]["vacf"], sp_w[k]["vacf_err"])
        if Dk is not None:
            for model, th in (("paper-w", d), ("extended-w", ext)):
                report.add(case["key"], "D", th["species"][k]["D"], Dk, ek, model)
        ref = next(i for i, s in enumerate(req["species"]) if s["density"] > 0)
        if k != ref:  # T_tr against the first host's, at the last time
            r = sp_w[k]["T_tr_series"][last] / sp_w[ref]["T_tr_series"][last]
            for model, th in (("paper-w", d), ("extended-w", ext)):
                t = th["species"][k]["T_tr"] / th["species"][ref]["T_tr"]
                report.add(case["key"], "ratio", t, r, None, model)
        if sp_w[k]["T_rot_series"] is not None and d["species"][k]["T_rot"] is not None:
            r = sp_w[k]["T_rot_series"][last] / sp_w[k]["T_tr_series"][last]
            for model, th in (("paper-w", d), ("extended-w", ext)):
                t = th["species"][k]["T_rot"] / th["species"][k]["T_tr"]
                report.add(case["key"], "ratio", t, r, None, model)
        j = picks[-1]
        cells.append("%s: MSD %s (paper) / %s (extended)" % (
            names[k], dev(d["species"][k]["msd"][j], sp_w[k]["msd"][j], None)[0],
            dev(ext["species"][k]["msd"][j], sp_w[k]["msd"][j], None)[0]))
    lines.append("\nObserved from the simulation's own cooling state (warm-up of %d collisions "
                 "per host particle, %d replicas, seed 2), at t = %s: %s.\n"
                 % (warm, replicas, fmt(times[picks[-1]]), "; ".join(cells)))


def case_summary(report, key, model="paper"):
    """Largest |deviation| of each kind in one case: (dev, dev/err) or None."""
    out = {}
    for kind in ("ratio", "cooling", "msd", "D"):
        rows = [r for r in report.rows if r[0] == key and r[1] == kind and r[5] == model]
        if rows:
            w = max(rows, key=lambda r: abs(r[3] / r[2] - 1))
            dv = w[3] / w[2] - 1
            out[kind] = (dv, abs(dv) / (w[4] / abs(w[2])) if w[4] else None)
    return out


def main():
    report = Report()
    report.energy = None
    lines, perf = [], []
    for case in CASES:
        print("validation: %s" % case["key"], file=sys.stderr, flush=True)
        run_case(case, report, lines, perf)

    head = []
    head.append("# Validation: theory against simulation\n")
    head.append("Generated by `make validation` (tools/validation.py), which runs "
                "`bin/granmix temperatures` and `bin/granmix simulate` on the cases below "
                "(fixed seeds: the same numbers on every run); do not edit by hand.%s\n"
                % (" **Quick run (particles / 10).**" if QUICK else ""))
    head.append(INTRO)

    head.append("## Summary\n")
    head.append("Largest deviation of each kind per case, simulation / model - 1, for the "
                "paper's model and for the extended model (`\"model\": \"extended\"`, "
                "docs/theory.md; in the HCS its temperatures are those of a non-Maxwellian "
                "HCS: the mixture of Maxwellians of section 6.9 where it has a root (here "
                "Fig. 1 and Fig. 2b in its log-normal family, Fig. 2 in its coupled one), "
                "the cumulant theory of section 6.7 where that has one, "
                "the paper's otherwise), and in "
                "brackets that "
                "deviation in units of its statistical error.  No parameter of either model "
                "is fitted to these simulations.\n")
    head.append("| case | T ratios paper | T ratios extended | cooling paper | cooling extended "
                "| MSD paper | MSD extended | D paper | D extended |")
    head.append("|---|---|---|---|---|---|---|---|---|")

    def cell(cs, kind):
        if kind not in cs:
            return "n/a"
        dv, sg = cs[kind]
        return "%+.1f %% (%s)" % (100 * dv, "%.0f" % sg if sg is not None else "n/a")
    for case in CASES:
        cs = case_summary(report, case["key"])
        ce = case_summary(report, case["key"], "extended")
        head.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            case["key"], cell(cs, "ratio"), cell(ce, "ratio"), cell(cs, "cooling"),
            cell(ce, "cooling"), cell(cs, "msd"), cell(ce, "msd"), cell(cs, "D"), cell(ce, "D")))
    head.append("")
    for model in ("paper", "extended"):
        mine = [r for r in report.rows if r[5] == model and r[1] in ("msd", "D")]
        worst = max(mine, key=lambda r: abs(r[3] / r[2] - 1))
        head.append("Largest MSD or D deviation of the %s model: %+.1f %% (%s, %s)." % (
            model, 100 * (worst[3] / worst[2] - 1), worst[0], worst[1]))
    paper_rows = [r for r in report.rows if r[5] == "paper"]
    worst = max(paper_rows, key=lambda r: abs(r[3] / r[2] - 1))
    others = [r for r in paper_rows if r[0] != worst[0]]
    worst2 = max(others, key=lambda r: abs(r[3] / r[2] - 1))
    head.append("Largest deviation of any kind (paper): %+.1f %% (%s, %s); outside that "
                "case %+.1f %% (%s, %s)." % (100 * (worst[3] / worst[2] - 1), worst[0],
                                             worst[1], 100 * (worst2[3] / worst2[2] - 1),
                                             worst2[0], worst2[1]))
    if report.energy is not None:
        head.append("The elastic rough gas keeps its energy to %.1e relative." % report.energy)
    head.append("")
    head.append("### From the simulation's own cooling state (warm-up)\n")
    head.append("The tables above start the simulation at the theory's HCS (Maxwellian "
                "velocities and spins, the theory's temperature ratios): what is measured "
                "early on includes the simulation's relaxation to its own state.  Here the "
                "same mixtures are simulated again with a warm-up (`\"simulation\": "
                "{\"warmup\": N}`: N collisions per host particle without observation, then "
                "every velocity and spin scaled by one factor so that the first species is "
                "back at its requested T_tr, which maps an HCS onto an HCS), so both models are compared "
                "with the simulation's own HCS.  Largest deviation per case (half the "
                "replicas of the runs above, seed 2); the \"no warm-up\" columns repeat the "
                "summary above.\n")
    head.append("| case | MSD paper (no warm-up) | MSD extended (no warm-up) | MSD paper "
                "(warm-up) | MSD extended (warm-up) | D paper (warm-up) | D extended "
                "(warm-up) | T ratios paper (warm-up) | T ratios extended (warm-up) |")
    head.append("|---|---|---|---|---|---|---|---|---|")
    for case in CASES:
        if case["request"].get("start", "hcs") != "hcs":
            continue
        cs = case_summary(report, case["key"])
        ce = case_summary(report, case["key"], "extended")
        ws = case_summary(report, case["key"], "paper-w")
        we = case_summary(report, case["key"], "extended-w")
        head.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            case["key"], cell(cs, "msd"), cell(ce, "msd"), cell(ws, "msd"), cell(we, "msd"),
            cell(ws, "D"), cell(we, "D"), cell(ws, "ratio"), cell(we, "ratio")))
    head.append("")
    for model in ("paper-w", "extended-w"):
        mine = [r for r in report.rows if r[5] == model and r[1] in ("msd", "D")]
        if mine:
            worst = max(mine, key=lambda r: abs(r[3] / r[2] - 1))
            head.append("Largest MSD or D deviation from the simulation's own HCS, %s model: "
                        "%+.1f %% (%s, %s)." % (model[:-2], 100 * (worst[3] / worst[2] - 1),
                                                 worst[0], worst[1]))
    head.append("")
    head.append("### The expected deviation the service reports (meta.model) beside the measured one\n")
    head.append("`meta.model.expected_deviation` (the worst species; value ± uncertainty) of "
                "each answer, read off the calibration map (data/calibration: seeded "
                "simulations of other mixtures; none of these cases is in it), beside the "
                "largest deviation measured here.  The map's MSD is defined at the end of a "
                "run of 20 tau_v (at most 5 tau0 of reduced time), the cases here run to "
                "other times, and the map observes every simulation after a warm-up (in "
                "its own HCS) while the measured column is the run from the theory's start "
                "(the warm-up table above has the MSD and D from the own HCS), so the "
                "comparison is indicative.\n")
    head.append("| case | model | temperatures: expected / measured | D: expected / measured "
                "| MSD: expected / measured |")
    head.append("|---|---|---|---|---|")

    def exp_cell(e, q):
        v = e[q]
        if v["value"] is None:
            return "n/a"
        return "%.0f ± %.0f %%" % (100 * v["value"], 100 * v["uncertainty"])

    def meas_cell(cs, kinds):
        vals = [abs(cs[k][0]) for k in kinds if k in cs]
        return "%.0f %%" % (100 * max(vals)) if vals else "n/a"
    for case in CASES:
        for model in ("paper", "extended"):
            e = report.expected[(case["key"], model)]
            cs = case_summary(report, case["key"], model)
            head.append("| %s | %s | %s / %s | %s / %s | %s / %s |" % (
                case["key"], model, exp_cell(e, "temperatures"), meas_cell(cs, ("ratio", "cooling")),
                exp_cell(e, "D"), meas_cell(cs, ("D",)), exp_cell(e, "msd"),
                meas_cell(cs, ("msd",))))
    head.append("")
    head.append("### The kinetic iterate\n")
    head.append("The extended model's temperatures with `\"kinetic_iterate\"` `never` (the "
                "closure's), the default `light_species` (one kinetic iterate for each light "
                "species among heavies, docs/theory.md 6.13; these are the extended columns "
                "above) and `always` (every species, 6.12; not the default, because on the "
                "calibration simulations it was worse than the closure where a spin tail is "
                "past the closure's pole), on every case whose extended HCS is a mixture of "
                "Maxwellians: the largest |simulation / model - 1| of the temperature ratios "
                "(T_tr against the first species', T_rot/T_tr), at the end of the run from the "
                "theory's start and from the simulation's own HCS (warm-up).\n")
    head.append("| case | from the start: never | default | always | own HCS: never | "
                "default | always |")
    head.append("|---|---|---|---|---|---|---|")
    for case in CASES:
        it = report.iterate.get(case["key"])
        if it is None:
            continue
        cells = []
        for part in ("start", "own"):
            v = it.get(part)
            cells += ["%.1f %%" % (100 * x) for x in v] if v else ["n/a"] * 3
        head.append("| %s | %s |" % (case["key"], " | ".join(cells)))
    head.append("")
    head.append(DISCUSSION)

    perf_lines = ["## Speed\n",
                  "Collisions per CPU second of the `granmix simulate` process (all its "
                  "threads; the theory, set-up and observations included).\n",
                  "| case | particles | collisions | wall time (s) | CPU time (s) | "
                  "collisions / CPU s |",
                  "|---|---|---|---|---|---|"]
    tot_c = tot_cpu = 0.0
    for key, c, s_wall, s_cpu, th, p in perf:
        perf_lines.append("| %s | %d | %.3g | %.1f | %.1f | %.3g |" % (key, p, c, s_wall, s_cpu,
                                                                    c / s_cpu))
        tot_c += c
        tot_cpu += s_cpu
    perf_lines.append("\nOverall: %.3g collisions per second per core." % (tot_c / tot_cpu))
    perf_lines.append("")

    text = "\n".join(head) + "\n" + "\n".join(perf_lines) + "\n## Cases\n\n" + "\n".join(lines)
    os.makedirs(os.path.dirname(OUT) or ".", exist_ok=True)
    with open(OUT, "w") as f:
        f.write(text)
    print("validation: wrote %s" % OUT, file=sys.stderr)


INTRO = """The simulation (core/dsmc.c) is a DSMC of the spatially homogeneous
Enskog-Boltzmann equation of the same mixture: the paper's collision rule
(eqs. v1v2 and the w' update, with e from k to i), pair collision rates
pi sigma_ki^2 g2_ki |v_ki| with the same g2 as the theory, an event-driven
majorant scheme (exact exponential waiting times, Poisson collision
counts), exact free-flight displacements, tracers as test particles.  It
starts from Maxwellians at the theory's temperatures at t = 0 (the HCS, or
the given ones) and then follows its own dynamics.  **Which comparison
point:** the case tables and the summary use that start, because it is what
`/v1/simulate` does by default and what the theory's answer describes (the
same initial state, then each its own dynamics), and because it is the
comparison the earlier numbers were measured on; the section "From the
simulation's own cooling state" repeats every HCS case with a warm-up
(`"warmup"`), so that both models are also compared with the simulation's
own HCS, where the velocity and spin distributions and the temperature
ratios have relaxed (for the heavy rough tracer that takes about 20 tau0,
so its rows at 10 tau0 above are inside that transient).  Both are
reported; neither is chosen for being closer.  Every simulated number
is a mean over independent replicas with its standard error; temperature
ratios carry propagated errors (correlations ignored), the Green-Kubo D an
upper-bound error.

**The simulation is validated by its own invariants, not by the theory**
(tests/unit/test_dsmc.c): per collision, momentum to round-off, each
particle's angular momentum about the contact point, g_n' = -eps g_n and
g_t' = -beta g_t (1e-13); energy conserved for eps = 1, beta = +-1 per
collision and over whole runs (1e-11; here 1e-14); the collision frequency
of an elastic mixture within its Poisson error; the density of the contact
vector; Haff's law (smooth, eps = 0.8: slope within 0.5 % of the Maxwellian
value, whose Sonine correction is about 0.3 %); the one-component HCS
ratio theta (eps = beta = 0.9: within 1 %); the same seed gives the same
numbers for any number of threads.  Short-time cooling rates from a
Maxwellian start, where the theory is exact, come out within 0.3 % (200
replicas of 2e5 particles, eps = 0.7, beta = 0).  And one case below is
checked against a result that does not come from the paper: for elastic
smooth spheres the exact D exceeds the first Chapman-Enskog approximation
(which is what the theory's tau_v reduces to there) by about 2 %.
"""

DISCUSSION = """## Where the theory deviates

The paper's model closes its equations with Maxwellian velocity and spin
distributions, uncorrelated with each other, and assumes an exponential
velocity memory in the reduced time (its D is T tau_v/m with tau_v from the
initial slope of the autocorrelation, a first-Sonine result).  The
extended model (docs/theory.md) replaces, in the HCS, the Maxwellian
temperatures by those of a non-Maxwellian HCS (cumulants a20, a02, a11 per
species, section 6: the non-linear theory of 6.7, for rough tracers first
the linear one with their orientation, 6.6; the paper's where these are
out of range, with a warning) and corrects the memory twice: the precession of the velocity about the spin (the mean
collisional force on a spinning rough particle has a part kappa v x w, so
the velocity across the spin turns and dephases: one third of the memory
along the spin, two thirds across it), and the second translational Sonine
term of the diffusive perturbation, with the anti-drag of the cooling
frame (D_2/D_1: 59/58 for elastic smooth spheres, below 1 for strongly
inelastic gases).  The simulation assumes neither.  Reading the tables
below:

- **Moderate inelasticity, moderate mass ratios** (Fig. 3, Fig. 4, the
  binary not in the paper, the q = 0 and smooth mixtures): temperature
  ratios within 1-3 %, cooling within 1 %; the paper's MSD 1-8 % above the
  simulation, the extended model's within 0.4-5.4 %.
- **The elastic rough gas**: the paper's D is 3 % above the simulation;
  the extended model's 2 % (MSD 1.5 %).  The smooth elastic gas checks the
  simulation against a known result: the exact D exceeds the first
  Chapman-Enskog value by about 2 %; the simulation's +1.5 % (D) and
  +1.8 % (MSD) against the paper's model become -0.2 % and -0.4 % against
  the extended one, whose second-Sonine factor there is 59/58.
- **A very heavy rough tracer** (m = 100 in a gas of m = 1) spins with
  T_rot/T_tr = 550 in the paper's HCS.  The paper's MSD is 4 times the
  simulated one from the paper's start (-75 %), and 60 times it in the
  tracer's own HCS (-98 %).  The extended model solves tracers from their
  own kinetic equation, without a closure (docs/theory.md 6.11): its
  answer is the tracer's true HCS, T_tr/T_gas = 3600 and T_rot/T_tr = 415
  instead of 4677 and 547, and an MSD at 10 tau0 1/61 of the paper's.  So
  it is compared with the simulation's own HCS (the warm-up table): MSD
  -3.4 %, temperature ratios +0.7 %, D -31 % at one standard error of the
  simulation's Green-Kubo integral (the tracer's velocity orbits with its
  spin, its memory oscillates and decays over longer than the run; the
  integral is taken over the whole run where it oscillates, and its
  first-lobe value, used before, was 6 times too large).  Its rows in the
  first table (+30.6 % temperatures, +1429 % MSD) compare it with a
  simulation that starts from the paper's Maxwellian state and is still
  relaxing towards that HCS at 10 tau0 (it takes about 20 tau0), i.e. with
  another state; they are shown, not hidden, and they are not its error.
  The tracer's warm-up is 12 000 collisions per host particle: a tracer's
  own collisions count in it, and the 3000 used before were about 9 of the
  heavy tracer's relaxation times, where its MSD is still 18 % high.  The
  lighter rough tracer (m = 10): within 0.5 % (temperatures) and 3.5 %
  (MSD) of its own HCS.  An independent test-particle Monte-Carlo
  (tools/tracer_check.py, written from the collision rule alone) agrees
  with the simulation's tracer within 1 % +- 1.4 % in the same spinning
  regime: the deviation of the paper's model is physics, not a bug of the
  simulation.
  Every other case's largest MSD deviation moves by at most 2.4 points
  between the two comparison points (most by under 1).
- **A host that does not cool** (elastic and perfectly rough among itself,
  a heavy rough tracer whose pair with it dissipates): the tracer's steady
  state is within 0.5 % (T_rot/T_tr), its MSD within 2.8 % (paper) and
  1.6 % (extended).
- **The cumulant theory of the temperatures** (rows "a20[..]" etc. give
  the extended model's cumulants beside the simulation's, and the
  orientation b the theory leaves out): where the cumulants are small it
  moves the temperature ratios onto the simulation, e.g. eps = 1 with
  beta = 0 from -3.6 % to +1.8 %, Fig. 4 from -3.6 % to +1.5 %.  At the first
  time shown (t about tau0/100) the simulation still carries its
  Maxwellian start at the paper's temperatures, so those early rows favour
  the paper.  The heavy rough tracer keeps the paper's temperatures
  (-22.2 %): its spin is oriented across its velocity (b = -0.40); the
  linear orientation theory of rough tracers (docs/theory.md 6.6) gives
  -0.31, beyond its range, and its spin-tail exponent (2.001) is far past
  the cumulant theory's pole (6.8), so the answer warns (for the m = 10
  tracer the orientation theory predicts -0.027 against the simulated
  -0.024, and is used).
- **Strong inelasticity and large mass ratios** (Fig. 1 and Fig. 2,
  eps = 0.5, phi = 0.31): the paper's temperature ratios are off by 2-31 %
  and the gas cools 6-12 % faster than it predicts.  The measured cumulants
  say why: the light species' a02 is 0.9 (Fig. 1) and about 2 (Fig. 2), a
  strongly non-Gaussian spin distribution that no low-order Sonine
  expansion describes (docs/theory.md 6.5); the exponent of its power-law
  spin tail (rows "spin tail exponent", docs/theory.md 6.8) is 4.67
  (Fig. 1) and 2.94 (Fig. 2), at or past mu = 4, the cumulant theory's
  pole (the answer warns).  The extended model's mixture of Maxwellians
  (docs/theory.md 6.9), a spread of temperatures that holds such a tail,
  has a root for all three, and the light species (m1, 96 % of whose
  collisions are with partners 100 and 500 times heavier) takes its
  temperatures from one kinetic iterate on it (docs/theory.md 6.13, the
  default).  Fig. 1's ratios go to -1.7 % (closure alone -4.7 %; cooling
  +2.9 %, the light species' MSD at t = 10^4 from -26.8 % to -7.1 %),
  Fig. 2 at beta = 0.9 from +7.5 % to -1.2 %, and at beta = -0.5, where
  the light species' T_rot/T_tr settles 31 % below the Maxwellian value
  within ~40 tau0 and stays (a steady state of the simulation, not a
  transient), to +1.1 % (closure alone -5.8 %) and every other ratio
  within 1.5 % at t = 10^4 (cooling -11.8 % -> -0.2 %, light MSD -13.6 %
  -> +1.3 %); the larger deviations of that case in the summary (+20 %)
  are at t = 102, while the simulation is still relaxing from its start at
  the paper's temperatures towards its HCS (from its own HCS: 0.9 %, the
  table "The kinetic iterate").  Its cumulants, fitted to nothing, land
  near the simulated ones (rows a20, a02, a11).  The Green-Kubo D is
  within 7.6 % of the extended model in all three (Fig. 2: 2.6 %; paper:
  up to 19 %).
- **eps = 1, beta = 0** and **nearly smooth particles** (beta = -0.9):
  T_rot/T_tr within 1-4 % even at T_rot/T_tr = 53; both models' MSD and D
  within 3.2 %.
- **A start far from the HCS** (given temperatures, the ODE path): the
  temperature ratios during the relaxation differ by up to 6 %, the MSD of
  the heavier species is up to 10 % below the paper's model and up to 6.4 %
  below the extended one, whose memory follows the instantaneous
  temperatures (docs/theory.md 2d).

These agree with what an independent DSMC found: temperatures within
about 1 % and MSD a few percent low at eps = 0.9; D about 2.5 % low for
eps = beta = 1; at the Fig. 1 mixture temperature ratios 3-10 % off,
faster cooling and the light species' MSD about 25 % lower at t = 1000.

Every answer carries `meta.model.expected_deviation`, read off a
calibration map of other simulations (docs/theory.md); the table above
("The expected deviation the service reports") compares it with the
deviations measured here.
"""


if __name__ == "__main__":
    main()
