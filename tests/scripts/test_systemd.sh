#!/usr/bin/env bash
# deploy/systemd/granmixd.service, checked offline by systemd's own tools,
# which need no running systemd (the suite runs in chroots whose PID 1 is
# not systemd): `systemd-analyze verify` in a scratch root that holds the
# unit, bin/granmixd at the unit's ExecStart path and the system's targets
# must print nothing at all (its warnings do not change its exit status, so
# any output counts as a failure); `systemd-analyze security --offline`
# must rate the exposure 2.0 or less and find each hardening setting the
# unit promises.  Two broken copies of the unit (a misspelt setting, the
# hardening removed) must fail the same checks.  Ends with
# "N passed, M failed".
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
GM_BIN=${GM_BIN:-$root/bin}
if [ -x /usr/bin/python3 ]; then PY=/usr/bin/python3; else PY=python3; fi
unit=$root/deploy/systemd/granmixd.service
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0
fail=0
check() {
    local name=$1
    shift
    if "$@"; then pass=$((pass + 1)); echo "ok - $name"; else fail=$((fail + 1)); echo "not ok - $name"; fi
}
if ! command -v systemd-analyze >/dev/null; then
    echo "not ok - systemd-analyze is not installed (make deps installs Debian's systemd)"
    echo "0 passed, 1 failed"
    exit 1
fi
echo "# PID 1 here is $(cat /proc/1/comm 2>/dev/null || echo '?'); systemd-analyze $(systemd-analyze --version | head -n 1)"

units=
for d in /usr/lib/systemd/system /lib/systemd/system; do
    [ -f "$d/multi-user.target" ] && { units=$d; break; }
done
# mkroot NAME UNITFILE: a scratch root with the unit and the binary it runs.
mkroot() {
    local r=$tmp/$1
    mkdir -p "$r/usr/local/bin" "$r/etc/systemd/system" "$r/usr/lib/systemd"
    cp "$GM_BIN/granmixd" "$r/usr/local/bin/granmixd"
    cp -a "$units" "$r/usr/lib/systemd/system"
    cp "$2" "$r/etc/systemd/system/granmixd.service"
    echo "$r"
}
# verify ROOT: systemd-analyze verify's exit status and output
verify() {
    systemd-analyze verify --man=no --root="$1" granmixd.service >"$tmp/verify.out" 2>&1
}
quiet_verify() { verify "$1" && [ ! -s "$tmp/verify.out" ]; }
# exposure ROOT: the overall exposure rating, e.g. 1.2
exposure() {
    systemd-analyze security --offline=yes --root="$1" granmixd.service 2>/dev/null |
        sed -n 's/.*Overall exposure level for granmixd.service: \([0-9.]*\).*/\1/p'
}
# hardened ROOT: every promised setting is in effect (security's own verdicts)
hardened() {
    systemd-analyze security --offline=yes --root="$1" --json=short granmixd.service 2>/dev/null |
        "$PY" -c '
import json, sys
got = {x["json_field"]: x["set"] for x in json.load(sys.stdin)}
want = ["UserOrDynamicUser", "ProtectSystem", "ProtectHome", "PrivateTmp", "PrivateDevices", "NoNewPrivileges",
        "CapabilityBoundingSet_CAP_SYS_ADMIN", "RestrictAddressFamilies_AF_PACKET", "RestrictNamespaces_user",
        "SystemCallFilter_privileged", "MemoryDenyWriteExecute", "ProtectKernelTunables", "ProtectKernelModules",
        "ProtectControlGroups", "LockPersonality", "RestrictRealtime", "RestrictSUIDSGID", "PrivateUsers",
        "SystemCallArchitectures", "UMask"]
missing = [w for w in want if got.get(w) is not True]
if missing:
    print("#   not in effect: " + ", ".join(missing))
sys.exit(1 if missing else 0)'
}

if [ -z "$units" ]; then
    echo "not ok - no system unit folder with multi-user.target"
    echo "0 passed, 1 failed"
    exit 1
fi
good=$(mkroot good "$unit")
check "systemd-analyze verify: no error, no warning" quiet_verify "$good"
[ -s "$tmp/verify.out" ] && sed 's/^/#   /' "$tmp/verify.out"
e=$(exposure "$good")
echo "# exposure: ${e:-none}"
check "systemd-analyze security: exposure ${e:-?} <= 2.0" \
    "$PY" -c "import sys; sys.exit(not (float(sys.argv[1] or 99) <= 2.0))" "${e:-}"
check "every hardening setting the unit promises is in effect" hardened "$good"
check "DynamicUser=yes and ProtectSystem=strict, as the unit's comments say" \
    eval 'grep -qx DynamicUser=yes "$unit" && grep -qx ProtectSystem=strict "$unit"'
check "ExecStart is where make install puts granmixd (PREFIX=/usr/local)" \
    grep -qx 'ExecStart=/usr/local/bin/granmixd' "$unit"
check "configuration by GRANMIXD_* variables, loopback by default" \
    grep -q '^Environment=GRANMIXD_BIND=127.0.0.1 GRANMIXD_PORT=8080$' "$unit"

# The checks themselves: each must catch a broken unit.
sed 's/^NoNewPrivileges=yes$/NoNewPrivilege=yes/' "$unit" >"$tmp/typo.service"
typo=$(mkroot typo "$tmp/typo.service")
check "a misspelt setting (NoNewPrivilege=) makes verify speak" eval '! quiet_verify "$typo"'
grep -vE '^(DynamicUser|Protect[A-Za-z]*|Private[A-Za-z]*|NoNewPrivileges|Restrict[A-Za-z]*|SystemCall[A-Za-z]*|MemoryDenyWriteExecute|LockPersonality|CapabilityBoundingSet|UMask)=' \
    "$unit" >"$tmp/soft.service"
soft=$(mkroot soft "$tmp/soft.service")
es=$(exposure "$soft")
check "the unit without its hardening rates above 2.0 (${es:-?}) and fails the settings check" \
    eval '"$PY" -c "import sys; sys.exit(not (float(sys.argv[1] or 0) > 2.0))" "${es:-}" && ! hardened "$soft" >/dev/null'

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
