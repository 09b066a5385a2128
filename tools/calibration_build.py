#!/usr/bin/env python3
"""The calibration map from the campaign: deviations of each model from the
simulation, the kernel bandwidths, and the compiled table.

    python3 tools/calibration_build.py BIN_DIR MAP.jsonl TABLE.c DEVIATIONS.json
    python3 tools/calibration_build.py BIN_DIR --deviations SET.jsonl OUT.json

For every simulated species of the campaign (tools/calibration_campaign.py)
and for each model ("paper", "extended"), runs `granmix msd` on the same
request and times and measures the relative deviation sim / model - 1:

  temperatures  the worst of T_tr,k / T_tr,0 (k > 0), T_rot,k / T_tr,k and
                the cooling T_k(t) / T_k(0), at the end of the run;
  D             the Green-Kubo D(0) of the simulation against the model's D;
  msd           the MSD at the end of the run.

Each comes with its statistical error (replica standard errors,
propagated).  The dimensionless groups of every species are the service's
own (meta.model.species[k].groups), so the map and the service cannot
disagree about where a mixture lies.  The kernel bandwidth of each model and
quantity is chosen by leave-one-out on the map alone; the held-out set is
never read here (tests/calibration/check.py reads it).
"""
import json
import math
import os
import subprocess
import sys

MODELS = ("paper", "extended")
QUANTITIES = ("temperatures", "D", "msd")
GROUPS = ("eps", "beta", "ln_mass_ratio", "ln_size_ratio", "inertia", "packing_fraction",
          "number_fraction", "spin_precession", "ln_temperature_ratio", "mixture_of_maxwellians",
          "hcs_correction")
# The last two groups belong to the extended model alone (calibration.h):
# 1 where its HCS is the mixture of Maxwellians, and how far its HCS moves
# from the paper's.  The paper model's answers do not carry them and its
# kernel does not use them.
PAPER_GROUPS = len(GROUPS) - 2


def granmix(bin_dir, endpoint, request):
    # GM_COMPUTE_SECONDS: a longer budget than the command's 10 s, for slow
    # builds (the sanitizer suite runs this on an instrumented binary)
    budget = os.environ.get("GM_COMPUTE_SECONDS")
    cmd = [os.path.join(bin_dir, "granmix")] + (["--compute-seconds", budget] if budget else [])
    p = subprocess.run(cmd + [endpoint], input=json.dumps(request), capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("granmix %s: %s" % (endpoint, p.stdout[:300]))
    return json.loads(p.stdout)


def ratio(a, ea, b, eb):
    r = a / b
    e = abs(r) * math.sqrt((ea / a) ** 2 + (eb / b) ** 2) if ea is not None and eb is not None \
        else None
    return r, e


def temperature_deviation(rec, k, tau0, want_ratio, want_rot_tr):
    """The worst (dev, stat error) of species k's temperatures at the run's
    last time, simulation / model - 1: its cooling against Haff's law with
    the model's tau0 (None: no cooling), its T_tr ratio to species 0
    (want_ratio, k > 0) and its T_rot / T_tr (want_rot_tr; None: no spin)."""
    times = rec["times"]
    last = len(times) - 1
    haff = (1 + times[last] / tau0) ** -2 if tau0 is not None else 1.0
    sim = rec["species"]
    s, ref_sim = sim[k], sim[0]
    parts = []  # (dev, err)
    # the cooling of the species itself
    c, ec = ratio(s["T_tr_series"][last], s["T_tr_series_err"][last],
                  s["T_tr_series"][0], s["T_tr_series_err"][0])
    parts.append((c / haff - 1, ec / haff if ec is not None else None))
    if k > 0:
        r, er = ratio(s["T_tr_series"][last], s["T_tr_series_err"][last],
                      ref_sim["T_tr_series"][last], ref_sim["T_tr_series_err"][last])
        parts.append((r / want_ratio - 1, er / want_ratio if er is not None else None))
    if s["T_rot_series"] is not None and want_rot_tr is not None:
        r, er = ratio(s["T_rot_series"][last], s["T_rot_series_err"][last],
                      s["T_tr_series"][last], s["T_tr_series_err"][last])
        parts.append((r / want_rot_tr - 1, er / want_rot_tr if er is not None else None))
    return max(parts, key=lambda p: abs(p[0]))


def deviations(bin_dir, rec, model):
    """Per species: groups, and (|dev|, stat error) per quantity (None when
    not measured)."""
    req = dict(rec["request"])
    req["times"] = rec["times"]
    req["model"] = model
    th = granmix(bin_dir, "msd", req)
    times = rec["times"]
    last = len(times) - 1
    sim = rec["species"]
    out = []
    for k, s in enumerate(sim):
        thk = th["species"][k]
        rot_tr = thk["T_rot"] / thk["T_tr"] if thk["T_rot"] is not None else None
        worst = temperature_deviation(rec, k, th["tau0"], thk["T_tr"] / th["species"][0]["T_tr"],
                                      rot_tr)
        temps = (abs(worst[0]), worst[1], worst[0])
        D = None
        if s["D"] is not None:
            D = (abs(s["D"] / thk["D"] - 1), s["D_err"] / thk["D"], s["D"] / thk["D"] - 1)
        m_th = thk["msd"][last]
        msd = (abs(s["msd"][last] / m_th - 1),
               s["msd_err"][last] / m_th if s["msd_err"][last] is not None else None,
               s["msd"][last] / m_th - 1)
        groups = th["meta"]["model"]["species"][k]["groups"]
        estimate = th["meta"]["model"]["species"][k]
        out.append({"groups": [groups.get(g) for g in GROUPS],
                    "temperatures": temps, "D": D, "msd": msd,
                    "estimate": {q: estimate[q] for q in QUANTITIES},
                    "density": rec["request"]["species"][k]["density"]})
    return out


def collect(bin_dir, path):
    rows = []
    with open(path) as f:
        recs = [json.loads(line) for line in f if line.strip()]
    for rec in sorted(recs, key=lambda r: r["id"]):
        if "failed" in rec:
            continue
        per_model = {m: deviations(bin_dir, rec, m) for m in MODELS}
        for k in range(len(rec["species"])):
            groups = per_model["paper"][k]["groups"][:PAPER_GROUPS] + \
                per_model["extended"][k]["groups"][PAPER_GROUPS:]
            rows.append({"id": rec["id"], "species": k,
                         "groups": groups,
                         "density": per_model["paper"][k]["density"],
                         "dev": {m: {q: per_model[m][k][q] for q in QUANTITIES}
                                 for m in MODELS},
                         "estimate": {m: per_model[m][k]["estimate"] for m in MODELS}})
    return rows


FLOOR = 0.01  # GM_CAL_FLOOR


def log_dev(d):
    return None if d is None else math.log(d[0] + FLOOR)


def kernel_loo(X, Y, h):
    """Leave-one-out mean squared error of the Nadaraya-Watson estimate of
    the log deviations, summed over the quantities (Y[i]: a list, None where
    not measured)."""
    err, n = 0.0, 0
    D2 = [[sum((a - b) ** 2 for a, b in zip(X[i], X[j])) for j in range(len(X))]
          for i in range(len(X))]
    for i in range(len(X)):
        for q in range(len(Y[i])):
            if Y[i][q] is None:
                continue
            sw = sy = 0.0
            for j in range(len(X)):
                if i == j or Y[j][q] is None:
                    continue
                w = math.exp(-0.5 * D2[i][j] / (h * h))
                sw += w
                sy += w * Y[j][q]
            if sw > 1e-300:
                err += (sy / sw - Y[i][q]) ** 2
                n += 1
    return err / max(n, 1)


def map_warmup(path):
    """The warm-up (collisions per host particle) every simulation of the map
    ran before its clocks started: one value for the whole map, since the
    service tells users to check against the same (0: none)."""
    with open(path) as f:
        values = {json.loads(line).get("warmup", 0) for line in f if line.strip()}
    if len(values) != 1:
        raise SystemExit("calibration: the map mixes warm-ups %s" % sorted(values))
    return values.pop()


def build_table(rows, table_path, warmup):
    if len(rows) > 4096:  # GM_CAL_MAX_ROWS
        raise SystemExit("calibration: %d rows, more than GM_CAL_MAX_ROWS" % len(rows))
    ng = len(GROUPS)
    scale = []
    for g in range(ng):
        vals = [r["groups"][g] for r in rows]
        mean = sum(vals) / len(vals)
        sd = math.sqrt(sum((v - mean) ** 2 for v in vals) / len(vals))
        scale.append(max(sd, 1e-3))
    X = [[r["groups"][g] / scale[g] for g in range(ng)] for r in rows]
    bandwidth, loo = {}, {}
    for m in MODELS:
        Y = [[log_dev(r["dev"][m][q]) for q in QUANTITIES] for r in rows]
        Xm = X if m == "extended" else [x[:PAPER_GROUPS] for x in X]
        best = min((kernel_loo(Xm, Y, h), h) for h in (0.2, 0.3, 0.4, 0.55, 0.75, 1.0))
        bandwidth[m] = best[1]
        loo[m] = math.sqrt(best[0])
        print("calibration: %-8s %d rows, bandwidth %.2f, leave-one-out rms of ln(|dev| + "
              "0.01): %.3f" % (m, len(rows), best[1], math.sqrt(best[0])), file=sys.stderr)
    lines = ["/* Generated by tools/calibration_build.py from data/calibration/map.jsonl;",
             " * do not edit (make validation-map regenerates it).  %d species rows of %d "
             "simulations. */" % (len(rows), len({r["id"] for r in rows})),
             "#include <math.h>", "", '#include "calibration.h"', "",
             "/* clang-format off */",
             "const gm_cal_row gm_cal_table[] = {"]

    def num(x):
        return repr(float(x))

    def f32(x):  # the table is single precision (calibration.h)
        t = "%.9g" % x
        return t + ("f" if any(ch in t for ch in ".e") else ".0f")
    for r in rows:
        devs = []
        for m in MODELS:
            devs.append("{" + ", ".join(f32(log_dev(r["dev"][m][q])) if r["dev"][m][q] is not None
                                        else "NAN" for q in QUANTITIES) + "}")
        lines.append("    {{%s}, {%s}}," % (", ".join(f32(g / sc) for g, sc in zip(r["groups"], scale)),
                                           ", ".join(devs)))
    lines.append("};")
    lines.append("const size_t gm_cal_table_rows = sizeof gm_cal_table / sizeof gm_cal_table[0];")
    lines.append("const double gm_cal_scale[GM_CAL_GROUPS] = {%s};" %
                 ", ".join(num(s) for s in scale))
    lines.append("const double gm_cal_bandwidth[2] = {%s};" %
                 ", ".join(num(bandwidth[m]) for m in MODELS))
    lines.append("const double gm_cal_loo_rms[2] = {%s};" % ", ".join(num(loo[m]) for m in MODELS))
    lines.append("const int gm_cal_warmup = %d;" % warmup)
    lines.append("/* clang-format on */")
    with open(table_path, "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    bin_dir = sys.argv[1]
    if sys.argv[2] == "--deviations":
        rows = collect(bin_dir, sys.argv[3])
        with open(sys.argv[4], "w") as f:
            json.dump(rows, f, separators=(",", ":"))
        return
    map_path, table_path, dev_path = sys.argv[2:5]
    rows = collect(bin_dir, map_path)
    build_table(rows, table_path, map_warmup(map_path))
    with open(dev_path, "w") as f:
        json.dump(rows, f, separators=(",", ":"))
    print("calibration: wrote %s (%d rows) and %s" % (table_path, len(rows), dev_path),
          file=sys.stderr)


if __name__ == "__main__":
    main()
