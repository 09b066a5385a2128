#!/usr/bin/env bash
# The dashboard in headless Chromium (tests/browser/dashboard.test.mjs): a real
# granmixd from $GM_BIN, Debian's /usr/bin/chromium driven by playwright-core.
# Installs what is missing first: chromium with apt-get (as root; `make test`
# has tried already), playwright-core with `npm ci --offline` from the
# registry's tarball committed in tests/browser/vendor/ (the lock file holds
# its integrity hash, the registry's own): no network is needed.  Skipped, with a message that
# says why, only when Chromium cannot be installed.  The node test runner
# prints the summary.
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
GM_BIN=${GM_BIN:-$root/bin}
dir=$root/tests/browser

if [ ! -x /usr/bin/chromium ] && [ "$(id -u)" = 0 ]; then
    echo "# installing chromium"
    { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
        --no-install-recommends chromium; } >/dev/null 2>&1
fi
if [ ! -x /usr/bin/chromium ]; then
    echo "# SKIP dashboard browser test: Debian's chromium is not installed and cannot be" \
         "(run 'sudo apt-get install chromium')"
    exit 0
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
cd "$root" && GM_BIN=$GM_BIN timeout 120 node --test "$dir/dashboard.test.mjs"
