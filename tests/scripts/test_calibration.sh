#!/usr/bin/env bash
# The model-error estimate (meta.model) against the held-out simulations of
# data/calibration/heldout*.jsonl (nine seeds), which the compiled map never saw
# (tests/calibration/check.py; no simulation is run).  Ends with "N passed, M failed".
set -u
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3
[ -x "$py" ] || py=python3
exec "$py" "$here/../calibration/check.py" "${GM_BIN:-$here/../../bin}"
