// The dashboard in a real browser: Debian's headless Chromium, driven by
// playwright-core, loads GET / from a real granmixd on a free port, runs the
// default example, checks every rendered number against the API, runs the
// copied curl command, triggers a validation error and checks that it is
// shown at the field, runs a sweep, and saves a screenshot.
//
//   bash tests/scripts/test_dashboard.sh   (starts the server, runs both files)
//
// GM_SCREENSHOT names the PNG (default build/dashboard.png; `make
// screenshot` writes docs/dashboard.png).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync, mkdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const shot = path.resolve(root, process.env.GM_SCREENSHOT || 'build/dashboard.png');
const CHROMIUM = process.env.GM_CHROMIUM || '/usr/bin/chromium';

let base, context, page, profile;
const problems = []; // console errors, CSP violations, page errors

// The server: started by tests/scripts/test_dashboard.sh (tests/http/harness.sh),
// which passes its address and stops it.
function serverBase() {
  const b = process.env.GM_DASHBOARD_BASE;
  if (!b) throw new Error('GM_DASHBOARD_BASE is not set: run tests/scripts/test_dashboard.sh');
  return b;
}

async function api(pathname, body) {
  const res = await fetch(base + pathname, {
    method: body === undefined ? 'GET' : 'POST',
    headers: { 'Content-Type': 'application/json' },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  return { status: res.status, doc: await res.json() };
}

before(async () => {
  base = serverBase();
  profile = mkdtempSync(path.join(tmpdir(), 'granmix-chromium-'));
  context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width: 1280, height: 900 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
  });
  page = context.pages()[0] || (await context.newPage());
  page.on('console', (m) => {
    // a 4xx answer is logged by the browser itself; the tests provoke those
    if (m.type() === 'error' && !/status of 4\d\d/.test(m.text())) problems.push('console: ' + m.text());
  });
  page.on('pageerror', (e) => problems.push('page error: ' + e.message));
  page.setDefaultTimeout(20000);
});

after(async () => {
  if (context) await context.close();
  if (profile) rmSync(profile, { recursive: true, force: true });
});

test('the page and its assets come from granmixd, with types and a strict CSP', async () => {
  const res = await page.goto(base + '/');
  assert.equal(res.status(), 200);
  assert.match(res.headers()['content-type'], /^text\/html/);
  assert.match(res.headers()['content-security-policy'], /default-src 'self'/);
  for (const [p, type] of [['/web/app.js', /^text\/javascript/], ['/web/style.css', /^text\/css/],
    ['/web/vendor/uPlot.iife.min.js', /^text\/javascript/]]) {
    const r = await fetch(base + p);
    assert.equal(r.status, 200, p);
    assert.match(r.headers.get('content-type'), type, p);
  }
});

test('the default example runs and every rendered number is the API\'s', async () => {
  await page.waitForSelector('#status[data-state="done"]');
  const example = (await api('/v1/example')).doc;
  const { status, doc } = await api('/v1/msd', example);
  assert.equal(status, 200);
  const cells = await page.$$eval('#results-body td', (tds) => tds.map((td) => ({
    k: Number(td.dataset.species), field: td.dataset.field, value: td.dataset.value,
    text: td.textContent,
  })));
  assert.equal(cells.length, doc.species.length * 5);
  for (const c of cells) {
    const v = doc.species[c.k][c.field];
    if (v === null) {
      assert.equal(c.text, '—');
      continue;
    }
    assert.equal(Number(c.value), v, `species ${c.k} ${c.field}`);
    assert.equal(c.text, Number(v).toPrecision(6), `species ${c.k} ${c.field} shown`);
  }
  const summary = await page.textContent('#summary');
  assert.ok(summary.includes(Number(doc.tau0).toPrecision(6)), summary);
  // the MSD chart: one canvas, a legend entry per species and the total
  assert.equal(await page.locator('#msd-plot canvas').count(), 1);
  const legend = await page.$$eval('#msd-plot .u-legend .u-label', (ls) => ls.map((l) => l.textContent));
  for (const sp of doc.species) assert.ok(legend.includes(sp.name), legend.join(','));
  assert.ok(legend.includes('total'));
});

test('the curl command shown gives the same answer', async () => {
  const cmd = await page.textContent('#curl-text');
  assert.match(cmd, /^curl -s/);
  assert.ok(cmd.includes(base + '/v1/msd'));
  const out = JSON.parse(execFileSync('bash', ['-c', cmd], { encoding: 'utf8' }));
  const example = (await api('/v1/example')).doc;
  const { doc } = await api('/v1/msd', example);
  assert.deepEqual(out.msd_total, doc.msd_total);
});

test('a validation error is shown at the field the problem document names', async () => {
  const mass = page.locator('input[data-pointer="/species/1/mass"]');
  await mass.fill('-1');
  await page.click('#compute');
  await page.waitForSelector('#status[data-state="error"]');
  assert.ok(await mass.evaluate((el) => el.classList.contains('invalid')));
  const msg = await mass.evaluate((el) => el.parentElement.querySelector('.field-error').textContent);
  assert.match(msg, /must be > 0/);
  // the API says the same about the same pointer
  const example = (await api('/v1/example')).doc;
  example.species[1].mass = -1;
  const { status, doc } = await api('/v1/msd', example);
  assert.equal(status, 422);
  assert.ok(doc.errors.some((e) => e.pointer === '/species/1/mass' && msg.includes(e.detail)));
  // a wrong type is named too (400), then everything is put right again
  await page.fill('#eps', 'abc');
  await page.click('#compute');
  await page.waitForFunction(() => document.querySelector('#eps').classList.contains('invalid'));
  await mass.fill('100');
  await page.fill('#eps', '0.5');
  await page.click('#compute');
  await page.waitForSelector('#status[data-state="done"]');
  assert.equal(await page.locator('.invalid').count(), 0);
});

test('a one-axis sweep streams into its chart', async () => {
  await page.selectOption('#sw-quantity', 'D');
  await page.click('#run-sweep');
  await page.waitForSelector('#sweep-status[data-state="done"]');
  const status = await page.textContent('#sweep-status');
  assert.match(status, /^40 of 40 points computed/);
  assert.equal(await page.locator('#sweep-plot canvas').count(), 1);
  assert.match(await page.textContent('#curl-text'), /\/v1\/sweep/);
  // an axis that names nothing in the request: the error is at the path field
  await page.fill('#sw-path', '/species/9/mass');
  await page.click('#run-sweep');
  await page.waitForSelector('#sweep-status[data-state="error"]');
  const msg = await page.locator('#sw-path').evaluate(
    (el) => el.parentElement.querySelector('.field-error').textContent);
  assert.match(msg, /past the end/);
  await page.fill('#sw-path', '/restitution/tangential');
  await page.click('#run-sweep');
  await page.waitForSelector('#sweep-status[data-state="done"]');
});

test('an error clears the stale results; fixing the field clears the marks and the box', async () => {
  await page.fill('#eps', '0.5');
  await page.click('#compute');
  await page.waitForSelector('#status[data-state="done"]');
  assert.ok((await page.locator('#results-body tr').count()) > 0);
  const mass = page.locator('input[data-pointer="/species/1/mass"]');
  await mass.fill('-5');
  await page.click('#compute');
  await page.waitForSelector('#status[data-state="error"]');
  assert.equal(await page.locator('#results-body tr').count(), 0, 'results of another request stay');
  assert.equal(await page.locator('#msd-plot canvas').count(), 0, 'a chart of another request stays');
  assert.equal(await page.locator('#summary').textContent(), '');
  assert.equal(await page.isVisible('#problem'), true);
  await mass.fill('100');
  assert.equal(await mass.evaluate((el) => el.classList.contains('invalid')), false);
  assert.equal(await page.isVisible('#problem'), false, 'the error box stays after the fix');
  await page.click('#compute');
  await page.waitForSelector('#status[data-state="done"]');
  assert.equal(await page.isVisible('#problem'), false);
  assert.ok((await page.locator('#results-body tr').count()) > 0);
});

test('the sweep chart names its axes by symbol and goes log over decades', async () => {
  await page.fill('#sw-path', '/restitution/tangential');
  await page.fill('#sw-from', '0.9');
  await page.fill('#sw-to', '-0.99');
  await page.fill('#sw-points', '12');
  await page.selectOption('#sw-spacing', 'linear');
  await page.selectOption('#sw-quantity', 'T_rot');
  await page.click('#run-sweep');
  await page.waitForSelector('#sweep-status[data-state="done"]');
  // uPlot draws the axis labels on its canvas; the chart's aria-label says them
  const label = await page.getAttribute('#sweep-plot', 'aria-label');
  assert.match(label, /^chart: T_rot against β \(tangential restitution\), logarithmic scale$/);
  const legend = await page.$$eval('#sweep-plot .u-legend .u-label', (ls) => ls.map((l) => l.textContent));
  assert.equal(legend[0], 'β (tangential restitution)', 'legend: ' + legend);
  // T_rot/T_tr grows like (1+β)^-2 towards β = -1: several decades, log axis
  assert.equal(await page.getAttribute('#sweep-plot', 'data-log-y'), 'yes');
  await page.fill('#sw-path', '/restitution/normal');
  await page.fill('#sw-from', '0.4');
  await page.fill('#sw-to', '0.6');
  await page.fill('#sw-points', '5');
  await page.selectOption('#sw-quantity', 'tau_v');
  await page.click('#run-sweep');
  await page.waitForSelector('#sweep-status[data-state="done"]');
  assert.match(await page.getAttribute('#sweep-plot', 'aria-label'), /against ε \(normal restitution\)$/);
  // τ_v of the three species stays within a decade: linear
  assert.equal(await page.getAttribute('#sweep-plot', 'data-log-y'), 'no');
});

test('at 700 px no table widens the page', async () => {
  await page.setViewportSize({ width: 700, height: 900 });
  await page.waitForTimeout(200);
  const widths = await page.evaluate(() => ({
    page: document.documentElement.scrollWidth,
    wraps: [...document.querySelectorAll('.table-wrap')].map((w) => w.getBoundingClientRect().right),
    // (uPlot's legends are tables too, inside the charts, which fit the width)
    tables: [...document.querySelectorAll('table')].filter((t) => !t.closest('.plot')).length,
    wrapped: document.querySelectorAll('.table-wrap table').length,
  }));
  await page.setViewportSize({ width: 1280, height: 900 });
  assert.ok(widths.page <= 700, 'the page is ' + widths.page + ' px wide');
  assert.ok(widths.wraps.every((r) => r <= 700), 'a table reaches ' + widths.wraps);
  assert.equal(widths.wrapped, widths.tables);
});

test('a favicon, and no request of the page gets a 404', async () => {
  const missing = [];
  const onResponse = (r) => { if (r.status() === 404) missing.push(r.url()); };
  page.on('response', onResponse);
  await page.goto(base + '/');
  await page.waitForSelector('#status[data-state="done"]');
  await page.waitForTimeout(300);
  page.off('response', onResponse);
  assert.deepEqual(missing, []);
  const href = await page.getAttribute('link[rel="icon"]', 'href');
  const res = await fetch(base + href);
  assert.equal(res.status, 200);
  assert.equal(res.headers.get('content-type'), 'image/svg+xml');
});

test('the expected model deviation is shown beside the numbers, and a simulation check overlays the simulated MSD', async () => {
  await page.fill('#t-to', '200');
  await page.fill('#t-points', '12');
  await page.click('#compute');
  await page.waitForSelector('#status[data-state="done"]');
  const req = await page.evaluate(() => JSON.parse(document.querySelector('#curl-text')
    .textContent.split("-d '")[1].split("' \\")[0]));
  const { doc } = await api('/v1/msd', req);
  const rows = await page.$$eval('#model-body tr', (trs) => trs.map((tr) =>
    [...tr.querySelectorAll('td')].map((td) => td.textContent)));
  assert.equal(rows.length, doc.species.length);
  doc.meta.model.species.forEach((sp, k) => {
    ['temperatures', 'D', 'msd'].forEach((q, j) => {
      const e = sp[q];
      assert.equal(rows[k][j], Math.round(100 * e.value) + ' % ± ' +
        Math.round(100 * e.uncertainty) + ' %', `species ${k} ${q}`);
    });
  });
  // the extended model through the form
  await page.selectOption('#model', 'extended');
  await page.click('#compute');
  await page.waitForSelector('#status[data-state="done"]');
  assert.match(await page.textContent('#model-note'), /model "extended"/);
  // the summary names the extended HCS's state, as meta.hcs.closure does
  const reqExt = await page.evaluate(() => JSON.parse(document.querySelector('#curl-text')
    .textContent.split("-d '")[1].split("' \\")[0]));
  const ext = (await api('/v1/msd', reqExt)).doc;
  const stateNames = {
    lognormal_mixture: 'a mixture of Maxwellians (log-normal spread)',
    coupled_mixture: 'a mixture of Maxwellians (velocity coupled to spin)',
    cumulants: 'the cumulant theory',
    maxwellian: 'Maxwellian',
  };
  assert.ok(ext.meta.hcs.closure in stateNames, ext.meta.hcs.closure);
  assert.ok((await page.textContent('#summary')).includes('HCS state: ' +
    stateNames[ext.meta.hcs.closure]), await page.textContent('#summary'));
  await page.click('#check-sim');
  await page.waitForSelector('#sim-status[data-state="done"]', { timeout: 60000 });
  const legend = await page.$$eval('#msd-plot .u-legend .u-label', (ls) => ls.map((l) => l.textContent));
  for (const sp of doc.species) assert.ok(legend.includes('simulated ' + sp.name), legend.join(','));
  assert.match(await page.textContent('#curl-text'), /\/v1\/simulate/);
  // from the HCS it warms up first, as the calibration map's simulations do
  assert.match(await page.textContent('#curl-text'), /"warmup":300/);
  // the kinetic iterate through the form: the summary says so exactly when
  // the API's answer to the same request does (meta.hcs.temperatures)
  await page.selectOption('#kinetic', 'finite_tails');
  await page.click('#compute');
  await page.waitForSelector('#status[data-state="done"]', { timeout: 60000 });
  const reqIt = await page.evaluate(() => JSON.parse(document.querySelector('#curl-text')
    .textContent.split("-d '")[1].split("' \\")[0]));
  assert.equal(reqIt.kinetic_iterate, 'finite_tails');
  const it = (await api('/v1/msd', reqIt)).doc;
  assert.equal((await page.textContent('#summary')).includes('one kinetic iterate'),
    it.meta.hcs.temperatures === 'kinetic_iterate', await page.textContent('#summary'));
  if (it.meta.hcs.temperatures === 'kinetic_iterate')
    assert.ok((await page.textContent('#summary')).includes('temperatures of ' +
      it.meta.hcs.iterated_species.join(', ')), await page.textContent('#summary'));
  // with the paper's model it is refused, and marked at its field
  await page.selectOption('#model', 'paper');
  await page.click('#compute');
  await page.waitForSelector('#status[data-state="error"]');
  assert.ok(await page.locator('#kinetic').evaluate((el) => el.classList.contains('invalid')));
  await page.selectOption('#kinetic', 'light_species');
  await page.selectOption('#model', 'extended');
  // per-pair restitution: a pair listed twice is marked at the pairs field
  await page.fill('#pairs', JSON.stringify([{ species: [0, 1], normal: 0.8 },
    { species: [1, 0], normal: 0.7 }]));
  await page.click('#compute');
  await page.waitForSelector('#status[data-state="error"]');
  assert.ok(await page.locator('#pairs').evaluate((el) => el.classList.contains('invalid')));
  await page.fill('#pairs', JSON.stringify([{ species: [0, 1], normal: 0.8 }]));
  await page.selectOption('#model', 'paper');
  await page.click('#compute');
  await page.waitForSelector('#status[data-state="done"]');
  assert.equal(await page.locator('.invalid').count(), 0);
});

test('no console errors, CSP violations or page errors; screenshot saved', async () => {
  await page.evaluate(() => window.scrollTo(0, 0));
  mkdirSync(path.dirname(shot), { recursive: true });
  await page.screenshot({ path: shot, fullPage: true });
  assert.deepEqual(problems, []);
});
