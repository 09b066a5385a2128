#!/usr/bin/env bash
# Per-pair restitution (restitution.pairs) through the command line: bytes
# equal to the mixture-wide values when the pairs repeat them, the
# simulation and sweeps, and every malformed pair refused with its pointer
# (tests/pairs/check.py).  Ends with "N passed, M failed".
set -u
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3
[ -x "$py" ] || py=python3
exec "$py" "$here/../pairs/check.py" "${GM_BIN:-$here/../../bin}"
