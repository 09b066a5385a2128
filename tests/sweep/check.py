#!/usr/bin/python3
"""Compares granmix sweeps with the held-back references.

    check.py GRANMIX [CASE...]

Runs `GRANMIX sweep` on each case of tests/sweep/cases.json (all when none
is named), with and without continuation, and compares every point with
tests/sweep/references.json (mpmath, tests/sweep/make_references.py):
T_tr, T_rot, tau_v, D, the cooling rate and tau0, and for msd the partial
and total MSD, each to a relative 1e-8, with every list of the same length
as the reference's; also D_k/D_1 for the Fig. 4 case.  Prints one "ok - " or
"not ok - " line per case and mode; exit 1 on any failure.
"""

import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
RTOL = 1e-8


def rel(a, b):
    if a is None or b is None:
        return 0.0 if a is None and b is None else float("inf")
    if b == 0:
        return abs(a)
    return abs(a - b) / abs(b)


def compare(case, got, ref):
    """Returns (worst relative difference, first complaint or None)."""
    worst = 0.0
    pts = got["points"]
    if len(pts) != len(ref["points"]):
        return worst, "%d points, expected %d" % (len(pts), len(ref["points"]))
    for p, r in zip(pts, ref["points"]):
        if p["index"] != r["index"] or p["values"] != r["values"]:
            return worst, "point %s: index/values %s %s" % (r["index"], p["index"], p["values"])
        if "response" not in p:
            return worst, "point %s failed: %s" % (r["index"], p["error"]["detail"])
        res, exp = p["response"], r["expected"]
        # Lists are compared whole: a missing or extra element is a failure
        # (zip alone would stop at the shorter one).
        if len(res.get("species", [])) != len(exp["species"]):
            return worst, "point %s: %d species, expected %d" % (
                r["values"], len(res.get("species", [])), len(exp["species"]))
        pairs = []
        for k, (s, e) in enumerate(zip(res["species"], exp["species"])):
            for f in ("T_tr", "T_rot", "tau_v", "D"):
                if f not in s:
                    return worst, "point %s species %d: no %s" % (r["values"], k, f)
                pairs.append(("species %d %s" % (k, f), s[f], e[f]))
            if "msd" in e:
                if len(s.get("msd", [])) != len(e["msd"]):
                    return worst, "point %s species %d: %d msd values, expected %d" % (
                        r["values"], k, len(s.get("msd", [])), len(e["msd"]))
                for j, (a, b) in enumerate(zip(s["msd"], e["msd"])):
                    pairs.append(("species %d msd[%d]" % (k, j), a, b))
            if case == "fig4_holdback" and k > 0:
                pairs.append(("D_%d/D_1" % (k + 1), s["D"] / res["species"][0]["D"],
                              e["D"] / exp["species"][0]["D"]))
        if "msd_total" in exp:
            if len(res.get("msd_total", [])) != len(exp["msd_total"]):
                return worst, "point %s: %d msd_total values, expected %d" % (
                    r["values"], len(res.get("msd_total", [])), len(exp["msd_total"]))
            for j, (a, b) in enumerate(zip(res["msd_total"], exp["msd_total"])):
                pairs.append(("msd_total[%d]" % j, a, b))
        for f in ("tau0", "cooling_rate"):
            if f not in res:
                return worst, "point %s: no %s" % (r["values"], f)
            pairs.append((f, res[f], exp[f]))
        for what, a, b in pairs:
            d = rel(a, b)
            worst = max(worst, d)
            if d > RTOL:
                return worst, "point %s %s: %r, expected %r (rel %.2g)" % (
                    r["values"], what, a, b, d)
    return worst, None


def main():
    granmix = sys.argv[1]
    cases = json.load(open(os.path.join(HERE, "cases.json")))
    refs = json.load(open(os.path.join(HERE, "references.json")))
    names = sys.argv[2:] or list(cases)
    failed = 0
    for name in names:
        for continuation in (True, False):
            sw = dict(cases[name]["sweep"], continuation=continuation)
            out = subprocess.run([granmix, "sweep"], input=json.dumps(sw), capture_output=True,
                                 text=True)
            label = "%s (continuation %s)" % (name, "on" if continuation else "off")
            if out.returncode != 0:
                print("not ok - %s: exit %d: %s" % (label, out.returncode, out.stdout[:300]))
                failed += 1
                continue
            worst, why = compare(name, json.loads(out.stdout), refs[name])
            if why:
                print("not ok - %s: %s" % (label, why))
                failed += 1
            else:
                print("ok - %s: %d points match the mpmath reference (worst relative %.1e)"
                      % (label, len(refs[name]["points"]), worst))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
