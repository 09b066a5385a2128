#!/usr/bin/env bash
# The extended model ("model": "extended") through the command line against
# an independent re-implementation of its formula (tests/extended/check.py).
# Ends with "N passed, M failed".
set -u
here=$(cd "$(dirname "$0")" && pwd)
py=/usr/bin/python3
[ -x "$py" ] || py=python3
exec "$py" "$here/../extended/check.py" "${GM_BIN:-$here/../../bin}"
