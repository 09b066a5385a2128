#!/usr/bin/env python3
"""The kinetic iterate (docs/theory.md 6.12) against the calibration
simulations it never saw.

    python3 tools/kinetic_iterate_judge.py BIN_DIR OUT.json SET.jsonl...
        [--always N]    also judge "always" on N other mixture states
    python3 tools/kinetic_iterate_judge.py --check OUT.json

For every simulated mixture of the sets, runs the extended model's
`temperatures` with "kinetic_iterate" "auto"; where the answer says it
applied the iterate (meta.hcs.temperatures), runs the same request with
"never" (the closure) and measures both against the simulation with the
calibration map's own temperature deviation (tools/calibration_build.py:
the worst of T_tr/T_tr,0, T_rot/T_tr and the cooling at the run's end,
simulation / model - 1).  Writes every species' pair of deviations and the
summary; --check judges the conditions of docs/theory.md 6.12 on it and
exits 1 when one fails.
"""
import json
import os
import random
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from calibration_build import granmix, temperature_deviation  # noqa: E402

MIXTURE_STATES = ("lognormal_mixture", "coupled_mixture")


def species_deviations(rec, answer):
    """(dev, stat error) per species of the record against one answer."""
    sp = answer["species"]
    out = []
    for k in range(len(rec["species"])):
        rot_tr = sp[k]["T_rot"] / sp[k]["T_tr"] if sp[k]["T_rot"] is not None else None
        out.append(temperature_deviation(rec, k, answer["tau0"], sp[k]["T_tr"] / sp[0]["T_tr"],
                                         rot_tr))
    return out


def judge_record(bin_dir, rec, mode):
    req = dict(rec["request"])
    req["model"] = "extended"
    req["kinetic_iterate"] = mode
    a = granmix(bin_dir, "temperatures", req)
    req["kinetic_iterate"] = "never"
    b = granmix(bin_dir, "temperatures", req)
    return a, b


def run(bin_dir, out_path, sets, n_always):
    rows, others = [], []
    for path in sets:
        name = os.path.basename(path)
        for line in open(path):
            rec = json.loads(line)
            req = dict(rec["request"])
            req["model"] = "extended"
            auto = granmix(bin_dir, "temperatures", req)
            hcs = auto["meta"]["hcs"]
            if hcs.get("temperatures") != "kinetic_iterate":
                if hcs.get("closure") in MIXTURE_STATES:
                    others.append((name, rec))
                continue
            req["kinetic_iterate"] = "never"
            closure = granmix(bin_dir, "temperatures", req)
            for k, (it, cl) in enumerate(zip(species_deviations(rec, auto),
                                             species_deviations(rec, closure), strict=True)):
                rows.append({"set": name, "id": rec["id"], "species": k, "mode": "auto",
                             "iterate": it[0], "iterate_err": it[1], "closure": cl[0],
                             "closure_err": cl[1], "n_species": len(rec["species"])})
    # "always" on other mixture states: a seeded choice, reported, not judged
    random.Random(1).shuffle(others)
    for name, rec in others[:n_always]:
        a, b = judge_record(bin_dir, rec, "always")
        for k, (it, cl) in enumerate(zip(species_deviations(rec, a), species_deviations(rec, b),
                                         strict=True)):
            rows.append({"set": name, "id": rec["id"], "species": k, "mode": "always",
                         "iterate": it[0], "iterate_err": it[1], "closure": cl[0],
                         "closure_err": cl[1], "n_species": len(rec["species"])})
    json.dump({"rows": rows}, open(out_path, "w"), indent=0)


def summary(rows):
    it = [abs(r["iterate"]) for r in rows]
    cl = [abs(r["closure"]) for r in rows]
    # a tie (the worst part is the cooling, which the iterate keeps) is
    # neither better nor worse
    better = sum(1 for a, b in zip(it, cl, strict=True) if a < b)
    worse = sum(1 for a, b in zip(it, cl, strict=True) if a > b)
    return {"species": len(rows), "median_iterate": statistics.median(it),
            "median_closure": statistics.median(cl), "worst_iterate": max(it),
            "worst_closure": max(cl), "better": better, "worse": worse,
            "ties": len(rows) - better - worse}


def check(out_path):
    rows = json.load(open(out_path))["rows"]
    auto = [r for r in rows if r["mode"] == "auto"]
    if not auto:
        print("FAIL no species where auto applies the iterate")
        return 1
    failed = 0
    for label, subset in (("auto, all", auto),
                          ("auto, mixtures", [r for r in auto if r["n_species"] > 1]),
                          ("auto, one species", [r for r in auto if r["n_species"] == 1]),
                          ("always (other mixture states, reported)",
                           [r for r in rows if r["mode"] == "always"])):
        if not subset:
            continue
        s = summary(subset)
        print("%-42s %4d species: median |dev| %.2f %% (closure %.2f %%), worst %.1f %% "
              "(closure %.1f %%), better in %d, worse in %d, the same in %d"
              % (label, s["species"], 100 * s["median_iterate"], 100 * s["median_closure"],
                 100 * s["worst_iterate"], 100 * s["worst_closure"], s["better"], s["worse"],
                 s["ties"]))
    s = summary(auto)
    conditions = [
        ("1. the median |deviation| falls", s["median_iterate"] < s["median_closure"]),
        ("2. the worst is at most 1 pt above the closure's",
         s["worst_iterate"] <= s["worst_closure"] + 0.01),
        ("3. better in more species than worse", s["better"] > s["worse"]),
    ]
    for text, ok in conditions:
        print("%s %s" % ("ok  " if ok else "FAIL", text))
        failed += 0 if ok else 1
    print("%d passed, %d failed" % (len(conditions) - failed, failed))
    return 1 if failed else 0


def main(argv):
    if len(argv) == 3 and argv[1] == "--check":
        return check(argv[2])
    n_always = 0
    if "--always" in argv:
        i = argv.index("--always")
        n_always = int(argv[i + 1])
        argv = argv[:i] + argv[i + 2:]
    if len(argv) < 4:
        print(__doc__)
        return 2
    run(argv[1], argv[2], argv[3:], n_always)
    return check(argv[2])


if __name__ == "__main__":
    sys.exit(main(sys.argv))
