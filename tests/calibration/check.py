#!/usr/bin/env python3
"""The model-error estimate against simulations kept out of the map.

    python3 tests/calibration/check.py BIN_DIR [HELDOUT.jsonl ...] [--min-fraction F]

data/calibration/heldout.jsonl and heldout_seed3.jsonl to heldout_seed12.jsonl
hold seeded simulations of mixtures drawn by the campaign's generator with
other seeds (tools/calibration_campaign.py --seed 2 to 12): none of them is
in the map.  Each set is judged on its own.  For every simulated species, model
and quantity, the service's meta.model estimate (the map interpolated at
that mixture) must bracket the measured deviation within a factor 2 plus 2
percentage points:  est/2 - 0.02 <= |measured| <= 2 est + 0.02.  Each
failure is listed; the suite fails when more than (1 - F) of the checks
fail (F = 0.93 by default; docs/theory.md states the share reached), and also
when any species lacks an estimate.  Every answer's meta.model must also
be well formed (value and uncertainty finite and >= 0).
Ends with "N passed, M failed"."""
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import calibration_build as CB  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))
from tally import Tally  # noqa: E402

MIN_FRACTION = 0.93
args = []
rest = iter(sys.argv[1:])
for a in rest:
    if a == "--min-fraction":  # its value is not a positional argument
        MIN_FRACTION = float(next(rest))
    elif not a.startswith("--"):
        args.append(a)
BIN = args[0] if args else os.path.join(ROOT, "bin")
HELD = args[1:] or [os.path.join(ROOT, "data", "calibration", name)
                   for name in ["heldout.jsonl"] + ["heldout_seed%d.jsonl" % s for s in range(3, 13)]]

TALLY = Tally(show_ok=False)
check = TALLY.check


def judge(path):
    """Checks one held-out set; prints its misses and shares."""
    name = os.path.basename(path)
    rows = CB.collect(BIN, path)
    total = good = 0
    by = {}
    for r in rows:
        for m in CB.MODELS:
            for q in CB.QUANTITIES:
                d = r["dev"][m][q]
                e = r["estimate"][m][q]
                check("%s point %d species %d %s %s: an estimate exists"
                      % (name, r["id"], r["species"], m, q),
                      e["value"] is not None and e["uncertainty"] is not None
                      and e["value"] >= 0 and e["uncertainty"] >= 0, str(e))
                if d is None or e["value"] is None:
                    continue
                meas, est = d[0], e["value"]
                ok = est / 2 - 0.02 <= meas <= 2 * est + 0.02
                total += 1
                good += ok
                t = by.setdefault((m, q), [0, 0])
                t[0] += ok
                t[1] += 1
                if not ok:
                    print("outside: %s point %d species %d %-8s %-12s measured %.3f (stat %.3f), "
                          "estimate %.3f +- %.3f" % (name, r["id"], r["species"], m, q, meas,
                                                     d[1] or 0, est, e["uncertainty"]))
    for (m, q), (g, t) in sorted(by.items()):
        print("bracketed: %s %-8s %-12s %d of %d (%.0f %%)" % (name, m, q, g, t, 100.0 * g / t))
    fraction = good / total if total else 0
    print("bracketed: %s %d of %d checks (%.1f %%) on %d held-out species"
          % (name, good, total, 100 * fraction, len(rows)))
    check("%s: at least %.0f %% of the held-out deviations bracketed" % (name, 100 * MIN_FRACTION),
          fraction >= MIN_FRACTION, "%.3f" % fraction)
    check("%s: held-out simulations read" % name, len(rows) >= 50, str(len(rows)))


for path in HELD:
    judge(path)
TALLY.finish()
