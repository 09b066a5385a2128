#!/usr/bin/env python3
"""The tracers of the extended model (docs/theory.md 6.11) against their
held-out simulations (data/tracer/heldout_sims.json: granmix simulate with
warm-ups of 12000, 24000 and 48000 collisions per host particle, the last
judged, the doubling from 24000 its convergence check).

Prints one table row per tracer and quantity: the paper's model, the
extended model and the simulation, with sim/model - 1.  With --check, exits
1 unless every extended temperature ratio is within 5 %, every extended MSD
within 10 %, and no extended column is more than 1 point worse than the
paper's (the conditions written before these simulations were run).

usage: tracer_judge.py BIN DATA [--check]
"""
import json
import os
import subprocess
import sys


def granmix(bin_dir, endpoint, req):
    p = subprocess.run([os.path.join(bin_dir, "granmix"), endpoint], input=json.dumps(req),
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit("granmix %s failed: %s" % (endpoint, p.stdout[:300]))
    return json.loads(p.stdout)


def main():
    bin_dir, data = sys.argv[1], sys.argv[2]
    check = "--check" in sys.argv
    cases = json.load(open(data))
    failures = []
    print("| seed | tracer | quantity | paper | extended | simulation | paper dev | extended dev |")
    print("|---|---|---|---|---|---|---|---|")
    for seed, case in sorted(cases.items(), key=lambda kv: int(kv[0])):
        req = dict(case["request"], times=case["times"])
        paper = granmix(bin_dir, "msd", req)
        ext = granmix(bin_dir, "msd", dict(req, model="extended"))
        runs = {r["warmup"]: r for r in case["runs"]}
        sim, half = runs[max(runs)], runs[sorted(runs)[-2]]
        host0 = next(k for k, s in enumerate(req["species"]) if s["density"] > 0)
        for k, sp in enumerate(req["species"]):
            if sp["density"] != 0:
                continue
            name = sp["name"]
            rows = []
            s = sim["species"][k]
            g = sim["species"][host0]

            def ratio_tr(d):
                return d["species"][k]["T_tr"] / d["species"][host0]["T_tr"]

            def ratio_rot(d):
                return d["species"][k]["T_rot"] / d["species"][k]["T_tr"]
            rows.append(("T_tr/T_gas", ratio_tr(paper), ratio_tr(ext),
                         s["T_tr_series"][0] / g["T_tr_series"][0], "T"))
            rows.append(("T_rot/T_tr", ratio_rot(paper), ratio_rot(ext),
                         s["T_rot_series"][0] / s["T_tr_series"][0], "T"))
            for j, t in enumerate(case["times"]):
                if t == 0:
                    continue
                rows.append(("MSD(t = %.4g)" % t, paper["species"][k]["msd"][j],
                             ext["species"][k]["msd"][j], s["msd"][j], "MSD"))
                drift = half["species"][k]["msd"][j] / s["msd"][j] - 1
                err = s["msd_err"][j] / s["msd"][j]
                if abs(drift) > 0.03 + 3 * err:
                    failures.append("seed %s %s: the simulation's MSD moved %.1f %% when its "
                                    "warm-up was doubled" % (seed, name, 100 * drift))
            # meta.model's estimate for the tracer must bracket what is
            # measured: est/2 - 2 points <= |deviation| <= 2 est + 2 points
            est = next(m for m in ext["meta"]["model"]["species"] if m["name"] == name)
            if est["source"] != "kinetic_tracer":
                failures.append("seed %s %s: meta.model's source is %s" % (seed, name, est["source"]))
            for kind, key in (("T", "temperatures"), ("MSD", "msd")):
                meas = max(abs(vs / ve - 1) for _, _, ve, vs, k2 in rows if k2 == kind)
                e = est[key]["value"]
                ok = e / 2 - 0.02 <= meas <= 2 * e + 0.02
                print("| %s | %s | %s: meta.model expects | | %.2g %% | measured %.2g %% | | %s |"
                      % (seed, name, key, 100 * e, 100 * meas, "brackets" if ok else "MISSES"))
                if not ok:
                    failures.append("seed %s %s: meta.model's %s estimate %.2g misses %.2g"
                                    % (seed, name, key, e, meas))
            for q, vp, ve, vs, kind in rows:
                dp, de = vs / vp - 1, vs / ve - 1
                print("| %s | %s | %s | %.5g | %.5g | %.5g | %+.1f %% | %+.1f %% |"
                      % (seed, name, q, vp, ve, vs, 100 * dp, 100 * de))
                limit = 0.05 if kind == "T" else 0.10
                if abs(de) > limit:
                    failures.append("seed %s %s %s: extended %+.1f %% (limit %.0f %%)"
                                    % (seed, name, q, 100 * de, 100 * limit))
                if abs(de) > abs(dp) + 0.01:
                    failures.append("seed %s %s %s: extended %+.1f %% worse than the paper's "
                                    "%+.1f %%" % (seed, name, q, 100 * de, 100 * dp))
    for f in failures:
        print("FAIL " + f)
    if check and failures:
        sys.exit(1)


if __name__ == "__main__":
    main()
