#!/usr/bin/env python3
"""The kinetic iterate (docs/theory.md 6.12) against the calibration
simulations.

    python3 tools/kinetic_iterate_judge.py BIN_DIR OUT.json --mode MODE
        [--sample N --seed S] [--exclude SEEN.json] SET.jsonl...
    python3 tools/kinetic_iterate_judge.py --check OUT.json LABEL

MODE "finite_tails": the simulated mixtures whose extended HCS is a mixture
of Maxwellians with every spin tail's fourth moment finite (the closure
alone, "kinetic_iterate": "never", says so); MODE "flagged": those with a
spin tail past the pole (run with "always", which applies the iterate
there); MODE "light_species": those where that rule (the request's default,
docs/theory.md 6.13) iterates at least one species, every species of them
judged (the others' ratios to the first species move too), each row marked
with whether its species was iterated and whether the mixture is flagged.  With --sample, N of them drawn with seed S, leaving out the
(set, id) pairs of SEEN.json.  For each, the extended model's
`temperatures` with the iterate and with "never" (the closure), both
measured against the simulation with the calibration map's own temperature
deviation (tools/calibration_build.py: the worst of T_tr/T_tr,0, T_rot/T_tr
and the cooling at the run's end, simulation / model - 1).  Writes every
species' pair of deviations, labelled MODE; --check judges the three
conditions of docs/theory.md 6.12 on the rows labelled LABEL (the others
are summarised) and exits 1 when one fails.

data/kinetic/flagged_states.json holds the first run (labels "flagged" and
"finite_tails_seen": the 40 mixture states that suggested the second test);
data/kinetic/finite_tails.json the second; data/kinetic/light_species.json
the held-out test of the light-species rule, on simulations drawn for it
(data/kinetic/light_species_seed13.jsonl and _seed14.jsonl,
tools/calibration_campaign.py --keep-iterated).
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


def flagged(answer):
    return any(s.get("spin_tail_exponent") is not None and s["spin_tail_exponent"] <= 4
               for s in answer["species"])


def run(bin_dir, out_path, mode, sets, sample, seed, seen):
    candidates = []
    for path in sets:
        name = os.path.basename(path)
        for line in open(path):
            rec = json.loads(line)
            if (name, rec["id"]) in seen:
                continue
            req = dict(rec["request"], model="extended", kinetic_iterate="never")
            closure = granmix(bin_dir, "temperatures", req)
            if closure["meta"]["hcs"].get("closure") not in MIXTURE_STATES:
                continue
            if mode == "light_species" or flagged(closure) == (mode == "flagged"):
                candidates.append((name, rec, closure))
    if sample is not None:
        random.Random(seed).shuffle(candidates)
        candidates = candidates[:sample]
    rows = []
    for name, rec, closure in candidates:
        req = dict(rec["request"], model="extended",
                   kinetic_iterate="always" if mode == "flagged" else mode)
        it = granmix(bin_dir, "temperatures", req)
        if it["meta"]["hcs"].get("temperatures") != "kinetic_iterate":
            if mode == "light_species":  # the rule picks no species here
                continue
            raise SystemExit("%s %d: the iterate was not applied" % (name, rec["id"]))
        iterated = it["meta"]["hcs"]["iterated_species"]
        for k, (a, b) in enumerate(zip(species_deviations(rec, it),
                                       species_deviations(rec, closure), strict=True)):
            rows.append({"set": name, "id": rec["id"], "species": k, "mode": mode,
                         "iterate": a[0], "iterate_err": a[1], "closure": b[0],
                         "closure_err": b[1], "n_species": len(rec["species"]),
                         "iterated": rec["request"]["species"][k]["name"] in iterated,
                         "flagged": flagged(closure)})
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


def summary_line(label, s):
    return ("%s %4d species: median |dev| %.2f %% (closure %.2f %%), worst %.1f %% "
            "(closure %.1f %%), better in %d, worse in %d, the same in %d"
            % (label, s["species"], 100 * s["median_iterate"], 100 * s["median_closure"],
               100 * s["worst_iterate"], 100 * s["worst_closure"], s["better"], s["worse"],
               s["ties"]))


def check(out_path, label):
    rows = json.load(open(out_path))["rows"]
    judged = [r for r in rows if r["mode"] == label]
    if not judged:
        print("FAIL no rows labelled %s" % label)
        return 1
    for mode in sorted({r["mode"] for r in rows}):
        for what, subset in (("all", [r for r in rows if r["mode"] == mode]),
                             ("mixtures", [r for r in rows if r["mode"] == mode and
                                           r["n_species"] > 1]),
                             ("one species", [r for r in rows if r["mode"] == mode and
                                              r["n_species"] == 1])):
            if not subset:
                continue
            print(summary_line("%-30s" % (mode + ", " + what), summary(subset)))
    s = summary(judged)
    conditions = [
        ("1. the median |deviation| falls", s["median_iterate"] < s["median_closure"]),
        ("2. the worst is at most 1 pt above the closure's",
         s["worst_iterate"] <= s["worst_closure"] + 0.01),
        ("3. better in more species than worse", s["better"] > s["worse"]),
    ]
    if label == "light_species":  # docs/theory.md 6.13's fourth condition
        for what, subset in (("iterated species", [r for r in judged if r["iterated"]]),
                             ("the others", [r for r in judged if not r["iterated"]]),
                             ("flagged mixtures", [r for r in judged if r["flagged"]]),
                             ("finite tails", [r for r in judged if not r["flagged"]])):
            if subset:
                print(summary_line("  %-20s" % what, summary(subset)))
        flagged_rows = [r for r in judged if r["flagged"]]
        f = summary(flagged_rows) if flagged_rows else None
        conditions.append(("4. on the flagged mixtures, the median falls and better outnumbers "
                           "worse", f is not None and f["median_iterate"] < f["median_closure"]
                           and f["better"] > f["worse"]))
    failed = 0
    for text, ok in conditions:
        print("%s %s (%s)" % ("ok  " if ok else "FAIL", text, label))
        failed += 0 if ok else 1
    print("%d passed, %d failed" % (len(conditions) - failed, failed))
    return 1 if failed else 0


def main(argv):
    if len(argv) == 4 and argv[1] == "--check":
        return check(argv[2], argv[3])
    opts, sets = {}, []
    rest = iter(argv[3:])
    for a in rest:
        if a in ("--mode", "--sample", "--seed", "--exclude"):
            opts[a] = next(rest)
        else:
            sets.append(a)
    if len(argv) < 4 or "--mode" not in opts or \
            opts["--mode"] not in ("finite_tails", "flagged", "light_species"):
        print(__doc__)
        return 2
    seen = set()
    if "--exclude" in opts:
        seen = {(r["set"], r["id"]) for r in json.load(open(opts["--exclude"]))["rows"]}
    run(argv[1], argv[2], opts["--mode"], sets,
        int(opts["--sample"]) if "--sample" in opts else None, int(opts.get("--seed", 1)), seen)
    return check(argv[2], opts["--mode"])


if __name__ == "__main__":
    sys.exit(main(sys.argv))
