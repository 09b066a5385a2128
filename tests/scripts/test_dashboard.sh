#!/usr/bin/env bash
# The dashboard in headless Chromium (tests/browser/dashboard.test.mjs): a real
# granmixd from $GM_BIN, Debian's /usr/bin/chromium driven by playwright-core.
# Installs what is missing first: chromium with apt-get (as root; `make test`
# has tried already), playwright-core with `npm ci --offline` from the
# registry's tarball committed in tests/browser/vendor/ (the lock file holds
# its integrity hash, the registry's own): no network is needed.  When
# Chromium cannot be installed the suite fails (it did not run).  Two files:
# the dashboard itself (dashboard.test.mjs) and hostile pages plus the
# dashboard behind a token (hostile.test.mjs).  Ends with "N passed, M failed".
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
GM_BIN=${GM_BIN:-$root/bin}
dir=$root/tests/browser

chromium=${GM_CHROMIUM:-/usr/bin/chromium}
export GM_CHROMIUM=$chromium
if [ ! -x "$chromium" ] && [ "$chromium" = /usr/bin/chromium ] && [ "$(id -u)" = 0 ]; then
    echo "# installing chromium"
    { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
        --no-install-recommends chromium; } >/dev/null 2>&1
fi
if [ ! -x "$chromium" ]; then
    # Not a skip: a suite that did not run has not passed.
    echo "not ok - $chromium is not there and cannot be installed (run 'sudo apt-get install chromium')"
    echo "0 passed, 1 failed"
    exit 1
fi
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
    echo "not ok - node and npm are needed for the browser test (Node.js 20)"
    exit 1
fi
# npm ci when playwright-core is missing or not the locked version
locked() {
    (cd "$dir" && node -e 'const l = require("./package-lock.json");
        const v = require("./node_modules/playwright-core/package.json").version;
        process.exit(l.packages["node_modules/playwright-core"].version === v ? 0 : 1)' 2>/dev/null)
}
if ! locked; then
    echo "# npm ci in tests/browser"
    if ! (cd "$dir" && npm ci --offline --no-audit --no-fund --loglevel=error >/dev/null); then
        echo "not ok - npm ci in tests/browser failed"
        exit 1
    fi
fi
cd "$root" || exit 1
GM_BIN=$GM_BIN timeout 180 node --test --test-reporter=tap "$dir/dashboard.test.mjs" \
    "$dir/hostile.test.mjs" >"${TMPDIR:-/tmp}/granmix-browser.$$" 2>&1
rc=$?
cat "${TMPDIR:-/tmp}/granmix-browser.$$"
passed=$(sed -n 's/^# pass \([0-9]*\)$/\1/p' "${TMPDIR:-/tmp}/granmix-browser.$$" | tail -1)
failed=$(sed -n 's/^# fail \([0-9]*\)$/\1/p' "${TMPDIR:-/tmp}/granmix-browser.$$" | tail -1)
rm -f "${TMPDIR:-/tmp}/granmix-browser.$$"
# a run that stopped early (timeout, crash) has a failure even if no test says so
[ "$rc" != 0 ] && [ "${failed:-0}" = 0 ] && failed=1
echo "${passed:-0} passed, ${failed:-1} failed"
[ "$rc" = 0 ] && [ "${failed:-1}" = 0 ]
