#!/usr/bin/env python3
"""The mixture-of-Maxwellians HCS (core/superstat.h) on the calibration map.

    superstat_map.py TOOL data/calibration/map.jsonl data/calibration/map_deviations.json

Runs TOOL (tools/superstat_hcs.c) on every map mixture and recomputes each
species' temperature deviation from the simulation with
tools/calibration_build.py's temperature_deviation (the worst of: the
species' cooling against Haff's law with tau0 = 2/zeta, its T_tr ratio to
species 0, its T_rot/T_tr, all at the run's last time), with the closure's temperatures
where it has an accepted root and the served extended model's deviation
(map_deviations.json) where it has none.  Prints the mean and median over
the map beside the paper's and the served extended model's.  None of the
docs/validation.md cases is in the map."""
import json
import statistics
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import calibration_build  # the map's own deviation metric (same directory)


def run(tool, rec):
    req = rec["request"]
    spec = ";".join("%r,%r,%r,%r" % (s["mass"], s["diameter"], s["density"], s.get("inertia", 0.4))
                    for s in req["species"])
    r = req["restitution"]
    p = subprocess.run([tool, repr(r["normal"]), repr(r["tangential"]), spec],
                       capture_output=True, text=True, timeout=600)
    return json.loads(p.stdout.strip().splitlines()[-1])


def deviation(rec, ss, k):
    sp = ss["species"][k]
    rot_tr = sp["rot_tr"] if sp["rot_tr"] > 0 else None
    return abs(calibration_build.temperature_deviation(rec, k, 2.0 / ss["zeta"], sp["ratio"],
                                                       rot_tr)[0])


def main():
    tool, map_path, dev_path = sys.argv[1:4]
    recs = [json.loads(line) for line in open(map_path) if line.strip()]
    recs = [r for r in recs if "failed" not in r]
    served = {(d["id"], d["species"]): d for d in json.load(open(dev_path))}
    with ThreadPoolExecutor(2) as ex:
        results = list(ex.map(lambda r: run(tool, r), recs))
    rows = []
    for rec, ss in zip(recs, results, strict=True):
        for k in range(len(rec["species"])):
            sv = served[(rec["id"], k)]
            paper = sv["dev"]["paper"]["temperatures"][0]
            ext = sv["dev"]["extended"]["temperatures"][0]
            new = deviation(rec, ss, k) if ss["accepted"] else ext
            rows.append((paper, ext, new, ss["accepted"]))
    if len(rows) != len(served):
        raise SystemExit("superstat_map: %d species, the map has %d" % (len(rows), len(served)))

    def line(name, i, sel):
        v = [r[i] for r in sel]
        return "%-44s mean %6.3f %%  median %6.3f %%" % (name, 100 * statistics.mean(v),
                                                          100 * statistics.median(v))
    acc = [r for r in rows if r[3]]
    print("calibration map: %d species of %d mixtures; the closure has an accepted root for %d "
          "species (%d mixtures)" % (len(rows), len(recs), len(acc),
                                     sum(1 for s in results if s["accepted"])))
    print(line("temperatures, paper", 0, rows))
    print(line("temperatures, extended (served)", 1, rows))
    print(line("temperatures, closure where it has a root", 2, rows))
    print(line("  where it has a root: served", 1, acc))
    print(line("  where it has a root: closure", 2, acc))
    better = sum(1 for r in acc if r[2] < r[1] - 0.005)
    worse = sum(1 for r in acc if r[2] > r[1] + 0.005)
    print("  closure better by > 0.5 point on %d species, worse on %d" % (better, worse))


if __name__ == "__main__":
    main()
