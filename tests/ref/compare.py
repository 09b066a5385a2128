#!/usr/bin/python3
"""Compare granmix output with the reference values (standard library only).

    compare.py split REFS DIR   write DIR/<id>.request.json per case and
                                DIR/list ("<id> <endpoint>" lines)
    compare.py check REFS DIR   read DIR/<id>.out.json and DIR/<id>.rc, compare
                                with the expected numbers, print one line per
                                failure, a summary of the worst relative error
                                per field category and "N passed, M failed";
                                exit status 1 if any case failed
    compare.py scan REFS DIR    the same files; a case passes when it is
                                answered and meta.error_estimate is >= the
                                largest relative error of its numbers

A number passes when |got - expected| <= rtol*|expected| + atol (rtol and
atol per field name, from the case, rtol tightened to the accuracy the
README claims for its category (CLAIMS); atol defaults to 0).  An expected null
must be null; a missing field, a wrong length or a non-number fails.
"""

import json
import math
import os
import sys

CATEGORIES = [
    ("HCS temperatures", ("T_tr", "T_rot", "T_tr_series", "T_rot_series")),
    ("cooling rates, tau0", ("cooling_rate_tr", "cooling_rate_rot", "cooling_rate", "tau0")),
    ("tau_v", ("tau_v", "tau_v_series")),
    ("D", ("D", "D_series")),
    ("closed-form msd", ("msd", "msd_total")),
    ("times (echo)", ("times",)),
]
GIVEN_SERIES = ("T_tr_series", "T_rot_series", "tau_v_series", "D_series", "msd", "msd_total")
GIVEN_CATEGORY = "given-start series"
# The accuracy README.md states, per category: a number must also be within
# this relative distance of the reference, whatever looser rtol the case
# file carries (its rtol is what the request asks for, 1e-10; this is what
# the code achieves and what users are told).
CLAIMS = {
    "HCS temperatures": 5e-15,
    "cooling rates, tau0": 5e-14,
    "tau_v": 5e-15,
    "D": 5e-15,
    "closed-form msd": 5e-14,
    "times (echo)": 1e-14,
    GIVEN_CATEGORY: 3e-13,
}


def category(case, field):
    if case["request"].get("start") == "given" and field in GIVEN_SERIES:
        return GIVEN_CATEGORY
    for name, fields in CATEGORIES:
        if field in fields:
            return name
    return "other"


def load_refs(path):
    with open(path) as f:
        return json.load(f)["cases"]


def case_id(j):
    return "%03d" % j


def split(refs, outdir):
    cases = load_refs(refs)
    os.makedirs(outdir, exist_ok=True)
    with open(os.path.join(outdir, "list"), "w") as lst:
        for j, c in enumerate(cases):
            cid = case_id(j)
            with open(os.path.join(outdir, cid + ".request.json"), "w") as f:
                json.dump(c["request"], f, indent=1)
            lst.write("%s %s\n" % (cid, c["endpoint"]))
    return 0


def _reject_constant(name):
    raise ValueError("not a JSON number: %s" % name)


def fmt(v):
    return repr(v) if isinstance(v, float) else json.dumps(v)


class Checker:
    def __init__(self):
        self.worst = {}     # category -> (rel, case, path)
        self.failures = []
        self.case_worst = 0.0   # largest relative error within the current case
        self.looseness = []     # (estimate / true error, case) per case

    def note(self, cat, rel, cname, path):
        w = self.worst.get(cat)
        if w is None or rel > w[0]:
            self.worst[cat] = (rel, cname, path)

    def compare(self, case, exp, got, path, field, out):
        cname = case["name"]
        if isinstance(exp, dict):
            if not isinstance(got, dict):
                out.append("FAIL case=%s field=%s got=%s expected=object"
                           % (cname, path or "/", fmt(got)[:80]))
                return
            for key, ev in exp.items():
                sub = "%s.%s" % (path, key) if path else key
                if key not in got:
                    out.append("FAIL case=%s field=%s missing (expected %s)"
                               % (cname, sub, fmt(ev)[:80]))
                    continue
                self.compare(case, ev, got[key], sub, key, out)
            return
        if isinstance(exp, list):
            if not isinstance(got, list) or len(got) != len(exp):
                glen = len(got) if isinstance(got, list) else fmt(got)[:40]
                out.append("FAIL case=%s field=%s length got=%s expected=%d"
                           % (cname, path, glen, len(exp)))
                return
            for i, (ev, gv) in enumerate(zip(exp, got)):
                if isinstance(ev, (dict, list)):
                    self.compare(case, ev, gv, "%s[%d]" % (path, i), field, out)
                else:
                    self.number(case, ev, gv, path, i, field, out)
            return
        self.number(case, exp, got, path, None, field, out)

    def number(self, case, ev, gv, path, index, field, out):
        cname = case["name"]
        idx = "" if index is None else " index=%d" % index
        if ev is None:
            if gv is not None:
                out.append("FAIL case=%s field=%s%s got=%s expected=null"
                           % (cname, path, idx, fmt(gv)))
            return
        if isinstance(gv, bool) or not isinstance(gv, (int, float)) or \
                not math.isfinite(gv):
            out.append("FAIL case=%s field=%s%s got=%s expected=%s"
                       % (cname, path, idx, fmt(gv)[:80], fmt(ev)))
            return
        rtol = min(case.get("rtol", {}).get(field, 1e-10),
                   CLAIMS.get(category(case, field), 1e-10))
        atol = case.get("atol", {}).get(field, 0.0)
        diff = abs(float(gv) - float(ev))
        rel = diff / abs(ev) if ev != 0 else (0.0 if diff == 0 else math.inf)
        if ev != 0:
            self.case_worst = max(self.case_worst, rel)
            self.note(category(case, field), rel, cname,
                      path + ("" if index is None else "[%d]" % index))
        if not diff <= rtol * abs(ev) + atol:
            out.append("FAIL case=%s field=%s%s got=%s expected=%s rel=%.3e (rtol %.0e%s)"
                       % (cname, path, idx, fmt(gv), fmt(ev), rel, rtol,
                          ", atol %.1e" % atol if atol else ""))


def check(refs, outdir):
    cases = load_refs(refs)
    chk = Checker()
    passed = failed = 0
    for j, case in enumerate(cases):
        cid = case_id(j)
        lines = []
        try:
            with open(os.path.join(outdir, cid + ".rc")) as f:
                rc = int(f.read().strip() or "-1")
        except (OSError, ValueError):
            rc = None
        text = ""
        try:
            with open(os.path.join(outdir, cid + ".out.json")) as f:
                text = f.read()
        except OSError:
            pass
        if rc != 0:
            lines.append("FAIL case=%s exit=%s output=%s"
                         % (case["name"], rc, " ".join(text.split())[:300]))
        else:
            try:
                got = json.loads(text, parse_constant=_reject_constant)
            except ValueError as e:
                got = None
                lines.append("FAIL case=%s output is not JSON (%s): %s"
                             % (case["name"], e, " ".join(text.split())[:200]))
            if got is not None:
                chk.case_worst = 0.0
                chk.compare(case, case["expected"], got, "", None, lines)
                # meta.error_estimate must never be smaller than the true error
                est = got.get("meta", {}).get("error_estimate") if isinstance(got, dict) else None
                if not isinstance(est, (int, float)) or isinstance(est, bool):
                    lines.append("FAIL case=%s meta.error_estimate missing" % case["name"])
                elif chk.case_worst > est:
                    lines.append("FAIL case=%s meta.error_estimate %.3e is below the true "
                                 "error %.3e" % (case["name"], est, chk.case_worst))
                elif chk.case_worst > 0:
                    chk.looseness.append((est / chk.case_worst, case["name"], est,
                                          chk.case_worst))
        if lines:
            failed += 1
            for ln in lines:
                print(ln)
        else:
            passed += 1
    print("worst relative error per category:")
    for name in [c[0] for c in CATEGORIES] + [GIVEN_CATEGORY, "other"]:
        w = chk.worst.get(name)
        if w is not None:
            print("  %-22s %.3e  (%s %s)" % (name, w[0], w[1], w[2]))
    if chk.looseness:
        chk.looseness.sort()
        lo, hi = chk.looseness[0], chk.looseness[-1]
        print("error_estimate / true error: tightest %.3g (%s: %.2e vs %.2e), "
              "loosest %.3g (%s: %.2e vs %.2e)" % (lo[0], lo[1], lo[2], lo[3],
                                                  hi[0], hi[1], hi[2], hi[3]))
    print("%d passed, %d failed" % (passed, failed))
    return 1 if failed or not cases else 0


def scan_errors(case, got):
    """Largest relative error of every number of the expected response in
    got, or a string saying what is missing.  An expected 0 (cooling rates
    without cooling) counts relative to the largest tau_v^-1."""
    exp = case["expected"]
    rate = max(1.0 / s["tau_v"] for s in exp["species"])
    worst = [0.0, ""]

    def walk(e, g, path):
        if isinstance(e, dict):
            if not isinstance(g, dict):
                return "%s: expected an object, got %s" % (path, fmt(g)[:40])
            for key, ev in e.items():
                if key not in g:
                    return "%s.%s missing" % (path, key)
                bad = walk(ev, g[key], "%s.%s" % (path, key) if path else key)
                if bad:
                    return bad
            return None
        if isinstance(e, list):
            if not isinstance(g, list) or len(g) != len(e):
                return "%s: length differs" % path
            for i in range(len(e)):
                bad = walk(e[i], g[i], "%s[%d]" % (path, i))
                if bad:
                    return bad
            return None
        if e is None:
            return None if g is None else "%s: expected null, got %s" % (path, fmt(g))
        if isinstance(g, bool) or not isinstance(g, (int, float)) or not math.isfinite(g):
            return "%s: expected %s, got %s" % (path, fmt(e), fmt(g)[:40])
        rel = abs(g - e) / abs(e) if e != 0 else abs(g) / (rate if "cooling" in path else 1.0)
        if rel > worst[0]:
            worst[0], worst[1] = rel, path
        return None

    bad = walk(exp, got, "")
    return bad if bad else (worst[0], worst[1])


def scan(refs, outdir):
    """Every case answered, and meta.error_estimate >= its true error."""
    cases = load_refs(refs)
    passed = failed = 0
    by_cat = {}
    for j, case in enumerate(cases):
        cid = case_id(j)
        cat = case["name"].rsplit("_", 1)[0]
        problem = None
        try:
            with open(os.path.join(outdir, cid + ".rc")) as f:
                rc = int(f.read().strip() or "-1")
            with open(os.path.join(outdir, cid + ".out.json")) as f:
                text = f.read()
        except (OSError, ValueError):
            rc, text = None, ""
        if rc != 0:
            problem = "not answered (exit %s): %s" % (rc, " ".join(text.split())[:240])
        else:
            got = json.loads(text, parse_constant=_reject_constant)
            est = got.get("meta", {}).get("error_estimate")
            res = scan_errors(case, got)
            if isinstance(res, str):
                problem = res
            elif not isinstance(est, (int, float)) or isinstance(est, bool) or not est > 0:
                problem = "meta.error_estimate missing or not > 0"
            else:
                ratio = res[0] / est
                w = by_cat.get(cat)
                if w is None or ratio > w[0]:
                    by_cat[cat] = (ratio, case["name"], res[0], est, res[1])
                if ratio > 1:
                    problem = "true error %.3e (%s) exceeds meta.error_estimate %.3e" % (
                        res[0], res[1], est)
        if problem:
            failed += 1
            print("FAIL case=%s %s" % (case["name"], problem))
        else:
            passed += 1
    print("worst true error / error_estimate per category:")
    overall = None
    for cat in sorted(by_cat):
        r = by_cat[cat]
        print("  %-16s %.3g  (%s: true %.2e at %s, estimate %.2e)" % (cat, r[0], r[1], r[2],
                                                                      r[4], r[3]))
        overall = r if overall is None or r[0] > overall[0] else overall
    if overall:
        print("worst ratio over the scan: %.3g (%s)" % (overall[0], overall[1]))
    print("%d passed, %d failed" % (passed, failed))
    return 1 if failed or not cases else 0


def main(argv):
    if len(argv) != 4 or argv[1] not in ("split", "check", "scan"):
        sys.stderr.write(__doc__)
        return 2
    if argv[1] == "split":
        return split(argv[2], argv[3])
    if argv[1] == "scan":
        return scan(argv[2], argv[3])
    return check(argv[2], argv[3])


if __name__ == "__main__":
    sys.exit(main(sys.argv))
