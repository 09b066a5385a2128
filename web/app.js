/* granmix dashboard: edits a request, sends it to this server's API and shows
 * the answer (a table and uPlot charts).  Every input carries the JSON Pointer
 * of the request field it edits (data-pointer), so a problem document's
 * errors[].pointer lands next to the field it names.  No framework, no
 * build step; uPlot (web/vendor, MIT) draws the charts. */
'use strict';

(function () {
  const $ = (id) => document.getElementById(id);
  const COLORS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b', '#e377c2',
    '#17becf', '#bcbd22', '#7f7f7f'];
  const NUMBER = /^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$/;
  const state = { msdPlot: null, sweepPlot: null, curl: '' };

  /* ---- the form -------------------------------------------------------- */

  /* A cell's input for field of species k. */
  function speciesInput(k, field, value, mode) {
    const td = document.createElement('td');
    const input = document.createElement('input');
    input.dataset.pointer = '/species/' + k + '/' + field;
    input.dataset.field = field;
    input.setAttribute('aria-label', field + ' of species ' + (k + 1));
    if (mode) input.inputMode = mode;
    input.value = value === undefined || value === null ? '' : String(value);
    const err = document.createElement('div');
    err.className = 'field-error';
    td.append(input, err);
    return td;
  }

  /* Renumbers the pointers of the species rows after one was removed. */
  function renumberSpecies() {
    [...$('species-body').rows].forEach((tr, k) => {
      tr.dataset.pointer = '/species/' + k;
      tr.querySelectorAll('input').forEach((input) => {
        input.dataset.pointer = '/species/' + k + '/' + input.dataset.field;
      });
    });
    updateSweepPaths();
  }

  function addSpecies(sp) {
    const body = $('species-body');
    const k = body.rows.length;
    const tr = document.createElement('tr');
    tr.dataset.pointer = '/species/' + k;
    tr.append(
      speciesInput(k, 'name', sp.name),
      speciesInput(k, 'mass', sp.mass, 'decimal'),
      speciesInput(k, 'diameter', sp.diameter, 'decimal'),
      speciesInput(k, 'density', sp.density, 'decimal'),
      speciesInput(k, 'inertia', sp.inertia, 'decimal'),
      speciesInput(k, 'T_tr', sp.T_tr, 'decimal'),
      speciesInput(k, 'T_rot', sp.T_rot, 'decimal'));
    const td = document.createElement('td');
    const rm = document.createElement('button');
    rm.type = 'button';
    rm.textContent = '×';
    rm.title = 'remove this species';
    rm.addEventListener('click', () => {
      if (body.rows.length > 1) {
        tr.remove();
        renumberSpecies();
      }
    });
    td.append(rm);
    tr.append(td);
    body.append(tr);
    updateSweepPaths();
  }

  /* A field's value for the request: a number when it reads as one, the
   * text otherwise (the server then names the field), nothing when empty. */
  function value(input) {
    const t = input.value.trim();
    if (t === '') return undefined;
    return NUMBER.test(t) ? Number(t) : t;
  }

  function setIf(obj, key, v) {
    if (v !== undefined) obj[key] = v;
  }

  /* The request the form describes (the contract's "Request"). */
  function buildRequest() {
    const species = [...$('species-body').rows].map((tr) => {
      const sp = {};
      tr.querySelectorAll('input').forEach((input) => {
        const v = input.dataset.field === 'name' ? (input.value.trim() || undefined) : value(input);
        setIf(sp, input.dataset.field, v);
      });
      return sp;
    });
    const req = {
      species,
      restitution: {},
      pair_correlation: $('g2').value,
      start: $('start').value,
      times: { spacing: $('t-spacing').value },
    };
    setIf(req.restitution, 'normal', value($('eps')));
    setIf(req.restitution, 'tangential', value($('beta')));
    const pairs = $('pairs').value.trim();
    if (pairs) {
      try {
        req.restitution.pairs = JSON.parse(pairs);
      } catch (e) {
        req.restitution.pairs = pairs; // the server names the field and what it must be
      }
    }
    if ($('model').value !== 'paper') req.model = $('model').value;
    if ($('kinetic').value !== 'light_species') req.kinetic_iterate = $('kinetic').value;
    setIf(req.times, 'from', value($('t-from')));
    setIf(req.times, 'to', value($('t-to')));
    setIf(req.times, 'points', value($('t-points')));
    return req;
  }

  function fillForm(req) {
    $('species-body').replaceChildren();
    (req.species || []).forEach(addSpecies);
    $('eps').value = req.restitution ? req.restitution.normal : '';
    $('beta').value = req.restitution ? req.restitution.tangential : '';
    $('g2').value = req.pair_correlation || 'py';
    $('start').value = req.start || 'hcs';
    $('model').value = req.model || 'paper';
    $('kinetic').value = req.kinetic_iterate || 'light_species';
    const pairs = req.restitution && req.restitution.pairs;
    $('pairs').value = pairs ? JSON.stringify(pairs) : '';
    const t = req.times || {};
    $('t-from').value = t.from !== undefined ? t.from : 0.01;
    $('t-to').value = t.to !== undefined ? t.to : 1e6;
    $('t-points').value = t.points !== undefined ? t.points : 50;
    $('t-spacing').value = t.spacing || 'log';
  }

  /* The parameters a sweep can vary, offered in the path field. */
  function updateSweepPaths() {
    const list = $('sw-paths');
    list.replaceChildren();
    const paths = ['/restitution/normal', '/restitution/tangential'];
    const n = $('species-body').rows.length;
    for (let k = 0; k < n; k++)
      for (const f of ['mass', 'diameter', 'density', 'inertia']) paths.push('/species/' + k + '/' + f);
    paths.push('/times/to');
    for (const p of paths) {
      const o = document.createElement('option');
      o.value = p;
      list.append(o);
    }
  }

  /* ---- problem documents ------------------------------------------------ */

  function clearErrors(scope) {
    scope.querySelectorAll('.invalid').forEach((el) => el.classList.remove('invalid'));
    scope.querySelectorAll('.field-error').forEach((el) => { el.textContent = ''; });
  }

  /* The element that shows errors at pointer: the field itself, else the
   * nearest enclosing pointer that has a field or an error slot. */
  function errorTarget(scope, pointer) {
    let p = pointer;
    for (;;) {
      const field = scope.querySelector('[data-pointer="' + CSS.escape(p) + '"]');
      if (field) {
        if (field.tagName === 'TR') {
          const slot = field.querySelector('.field-error');
          return { field, slot };
        }
        return { field, slot: field.parentElement.querySelector('.field-error') };
      }
      const slot = scope.querySelector('[data-error-for="' + CSS.escape(p) + '"]');
      if (slot) return { field: null, slot };
      if (p === '') return null;
      p = p.slice(0, p.lastIndexOf('/'));
    }
  }

  /* Shows a problem document: each error next to its field, the summary in
   * box.  Returns how many errors found a field. */
  function showProblem(doc, scope, box) {
    let placed = 0;
    const unplaced = [];
    for (const e of doc.errors || []) {
      const t = errorTarget(scope, e.pointer);
      if (t && t.field) {
        t.field.classList.add('invalid');
        t.field.title = e.detail;
      }
      if (t && t.slot) {
        t.slot.textContent = (t.slot.textContent ? t.slot.textContent + '; ' : '') + e.detail;
        placed++;
      } else {
        unplaced.push((e.pointer || '(request)') + ': ' + e.detail);
      }
    }
    box.hidden = false;
    box.replaceChildren();
    const h = document.createElement('strong');
    h.textContent = (doc.status || '') + ' ' + (doc.title || 'Error');
    const d = document.createElement('div');
    d.textContent = doc.detail || '';
    box.append(h, d);
    for (const u of unplaced) {
      const li = document.createElement('div');
      li.textContent = u;
      box.append(li);
    }
    return placed;
  }

  /* Every mark of an earlier problem, in both panels: a new run starts
   * clean, and what it finds is shown afresh. */
  function resetProblems() {
    clearErrors($('mixture'));
    clearErrors($('sweep'));
    $('problem').hidden = true;
    $('sweep-problem').hidden = true;
  }

  /* An edited field is no longer the one the problem named: its mark goes,
   * and the problem boxes with the last mark. */
  function onEdit(ev) {
    const field = ev.target;
    if (!field.classList || !field.classList.contains('invalid')) return;
    field.classList.remove('invalid');
    field.removeAttribute('title');
    const slot = field.tagName === 'TR' ? null : field.parentElement.querySelector('.field-error');
    if (slot) slot.textContent = '';
    if (!document.querySelector('.invalid')) {
      $('problem').hidden = true;
      $('sweep-problem').hidden = true;
    }
  }

  /* ---- results ---------------------------------------------------------- */

  /* No results: what is on screen must be the answer to what the form says. */
  function clearResults() {
    $('results-body').replaceChildren();
    $('summary').textContent = '';
    $('warnings').replaceChildren();
    if (state.msdPlot) state.msdPlot.destroy();
    state.msdPlot = null;
    $('msd-plot').replaceChildren();
  }

  function fmt(x) {
    if (x === null || x === undefined) return '—';
    return Number(x).toPrecision(6);
  }

  function cell(tr, x, field, k) {
    const td = document.createElement('td');
    td.textContent = fmt(x);
    td.dataset.field = field;
    td.dataset.species = String(k);
    td.dataset.value = x === null || x === undefined ? '' : String(x);
    tr.append(td);
  }

  /* meta.hcs.closure of the extended model: the state its HCS is
   * (docs/theory.md 6.9) */
  const CLOSURES = {
    lognormal_mixture: 'a mixture of Maxwellians (log-normal spread)',
    coupled_mixture: 'a mixture of Maxwellians (velocity coupled to spin)',
    cumulants: 'the cumulant theory',
    maxwellian: 'Maxwellian',
  };

  function showResults(res) {
    const body = $('results-body');
    body.replaceChildren();
    res.species.forEach((sp, k) => {
      const tr = document.createElement('tr');
      const th = document.createElement('th');
      th.textContent = sp.name;
      th.style.color = COLORS[k % COLORS.length];
      tr.append(th);
      cell(tr, sp.T_tr, 'T_tr', k);
      cell(tr, sp.T_rot, 'T_rot', k);
      cell(tr, sp.cooling_rate_tr, 'cooling_rate_tr', k);
      cell(tr, sp.tau_v, 'tau_v', k);
      cell(tr, sp.D, 'D', k);
      body.append(tr);
    });
    const m = res.meta || {};
    $('summary').textContent = 'cooling rate ξ = ' + fmt(res.cooling_rate) + ', τ0 = ' +
      fmt(res.tau0) + ', packing fraction φ = ' + fmt(m.packing_fraction) + ', method ' +
      (m.method || '?') + (m.hcs ? ', HCS in ' + m.hcs.iterations + ' iterations' : '') +
      (m.hcs && m.hcs.closure ? ', HCS state: ' + (CLOSURES[m.hcs.closure] || m.hcs.closure) : '') +
      /* meta.hcs.temperatures: one kinetic iterate on that state (6.12) */
      (m.hcs && m.hcs.temperatures === 'kinetic_iterate'
        ? '; temperatures of ' + m.hcs.iterated_species.join(', ') +
          ' from one kinetic iterate on it (Monte-Carlo)' : '') +
      /* meta.hcs.tracers: tracers from their own kinetic equation (6.11) */
      (m.hcs && m.hcs.tracers ? '; tracers from their own kinetic equation (Monte-Carlo)' : '');
    const w = $('warnings');
    w.replaceChildren();
    for (const text of m.warnings || []) {
      const li = document.createElement('li');
      li.textContent = text;
      w.append(li);
    }
    showModel(m.model);
    state.lastRes = res;
    state.sim = null;
    setStatus($('sim-status'), '', '');
    plotMsd(res);
  }

  /* meta.model: the expected deviation of each species' numbers from a
   * simulation of the same mixture, beside the numbers. */
  function pct(e) {
    if (!e || e.value === null || e.value === undefined) return '—';
    return Math.round(100 * e.value) + ' % ± ' + Math.round(100 * e.uncertainty) + ' %';
  }

  function showModel(model) {
    const body = $('model-body');
    body.replaceChildren();
    if (!model) {
      $('model-note').textContent = '';
      return;
    }
    model.species.forEach((sp, k) => {
      const tr = document.createElement('tr');
      const th = document.createElement('th');
      th.textContent = sp.name;
      th.style.color = COLORS[k % COLORS.length];
      tr.append(th);
      for (const q of ['temperatures', 'D', 'msd']) {
        const td = document.createElement('td');
        td.textContent = pct(sp[q]);
        td.dataset.quantity = q;
        if (sp[q] && sp[q].value > 0.1) td.className = 'large-deviation';
        tr.append(td);
      }
      body.append(tr);
    });
    $('model-note').textContent = 'model "' + model.name + '": the expected |simulation / ' +
      'model − 1|, from a calibration map of ' + model.map_rows + ' simulated species ' +
      '(docs/theory.md). "check with a simulation" runs /v1/simulate on this mixture ' +
      '(from the HCS after a warm-up, as the map).';
  }

  /* Runs /v1/simulate on the form's mixture and overlays the simulated MSD
   * (points with error bars) on the plot.  From the HCS it first warms up
   * (300 collisions per host particle), as the calibration map does
   * (gm_cal_warmup of core/calibration_table.c, which the service's
   * warnings quote), so the overlay is the simulation's own cooling state
   * that the expected deviation describes.  The extended model's tracers
   * are their own HCS, which a heavy tracer reaches only after about 12000
   * (its own collisions count; docs/theory.md 6.11, GM_TRACER_CHECK_WARMUP). */
  async function checkSimulation() {
    const req = buildRequest();
    req.simulation = { particles: 20000, replicas: 4, seed: 1 };
    const tracers = req.model === 'extended' &&
      (req.species || []).some((s) => Number(s.density) === 0);
    if ((req.start || 'hcs') === 'hcs') req.simulation.warmup = tracers ? 12000 : 300;
    setCurl(curlFor('/v1/simulate', req));
    setStatus($('sim-status'), 'simulating…', 'busy');
    const t0 = performance.now();
    let res;
    try {
      res = await api('/v1/simulate', {
        method: 'POST',
        headers: { 'Content-Type': 'application/json', Accept: 'application/json' },
        body: JSON.stringify(req),
      });
    } catch (e) {
      setStatus($('sim-status'), 'the server cannot be reached: ' + e.message, 'error');
      return;
    }
    const doc = await res.json();
    if (!res.ok) {
      tokenNeeded(res);
      setStatus($('sim-status'), doc.title + ': ' + (doc.detail || ''), 'error');
      return;
    }
    state.lastRes = doc;
    state.sim = doc.simulation;
    showResults(doc);
    state.sim = doc.simulation;
    plotMsd(doc);
    setStatus($('sim-status'), 'simulated ' + doc.simulation.collisions.toPrecision(3) +
      ' collisions in ' + Math.round(performance.now() - t0) + ' ms: points with error bars',
    'done');
  }

  /* Tick labels that stay readable over many decades. */
  function tick(v) {
    if (v === 0) return '0';
    const a = Math.abs(v);
    if (a >= 1e5 || a < 1e-3) {
      const e = Math.round(Math.log10(a));
      return Math.abs(a / Math.pow(10, e) - 1) < 1e-9 ? (v < 0 ? '-' : '') + '1e' + e
        : v.toExponential(1);
    }
    return String(Number(v.toPrecision(6)));
  }
  const ticks = (u, splits) => splits.map((v) => (v === null ? '' : tick(v)));

  /* The charts follow the window's width (a narrow window must not scroll
   * sideways because of them). */
  function fitPlots() {
    for (const [p, id] of [[state.msdPlot, 'msd-plot'], [state.sweepPlot, 'sweep-plot']]) {
      if (p) p.setSize({ width: plotWidth($(id)), height: p.height });
    }
  }

  function plotWidth(el) {
    return Math.max(320, Math.min(el.clientWidth || 800, 1100));
  }

  /* Partial MSDs (solid) and the total (dashed), log-log. */
  function plotMsd(res) {
    const el = $('msd-plot');
    const keep = res.times.map((t, j) => t > 0 && res.msd_total[j] > 0);
    const pick = (a) => a.filter((_, j) => keep[j]);
    const data = [pick(res.times)];
    const series = [{ label: 't' }];
    res.species.forEach((sp, k) => {
      data.push(pick(sp.msd).map((v) => (v > 0 ? v : null)));
      series.push({ label: sp.name, stroke: COLORS[k % COLORS.length], width: 2,
        points: { show: false } });
    });
    data.push(pick(res.msd_total));
    series.push({ label: 'total', stroke: '#000', width: 1.5, dash: [8, 5],
      points: { show: false } });
    // the simulation, when checked: one points-only series per species and
    // its standard errors drawn as bars by the draw hook
    const sim = state.sim;
    const simSeries = [];
    if (sim) {
      sim.species.forEach((sp, k) => {
        simSeries.push({ index: data.length, err: pick(sp.msd_err || []) });
        data.push(pick(sp.msd).map((v) => (v > 0 ? v : null)));
        series.push({ label: 'simulated ' + sp.name, stroke: COLORS[k % COLORS.length],
          width: 0, points: { show: true, size: 5, fill: COLORS[k % COLORS.length] } });
      });
    }
    const errorBars = (u) => {
      const ctx = u.ctx;
      for (const s of simSeries) {
        ctx.save();
        ctx.strokeStyle = series[s.index].stroke;
        ctx.lineWidth = 1;
        data[s.index].forEach((v, j) => {
          const e = s.err[j];
          if (v === null || e === null || e === undefined || !(v - e > 0)) return;
          const x = u.valToPos(data[0][j], 'x', true);
          const y0 = u.valToPos(v - e, 'y', true);
          const y1 = u.valToPos(v + e, 'y', true);
          ctx.beginPath();
          ctx.moveTo(x, y0);
          ctx.lineTo(x, y1);
          ctx.stroke();
        });
        ctx.restore();
      }
    };
    const opts = {
      width: plotWidth(el),
      height: 380,
      scales: { x: { time: false, distr: 3, log: 10 }, y: { distr: 3, log: 10 } },
      axes: [{ label: 't', values: ticks }, { label: '⟨R²(t)⟩', size: 70, values: ticks }],
      series,
      hooks: { draw: [errorBars] },
    };
    if (state.msdPlot) state.msdPlot.destroy();
    el.replaceChildren();
    state.msdPlot = new uPlot(opts, data, el);
  }

  /* ---- the bearer token (granmixd --token-file) -------------------------- */
  // Kept for this tab only (sessionStorage), never put in a URL; sent as
  // Authorization: Bearer on every call to the API.

  const TOKEN_KEY = 'granmix-token';

  function token() {
    try {
      return sessionStorage.getItem(TOKEN_KEY) || '';
    } catch (e) {
      return '';
    }
  }

  function api(path, init) {
    const opts = Object.assign({}, init || {});
    const headers = new Headers(opts.headers || {});
    const t = token();
    if (t) headers.set('Authorization', 'Bearer ' + t);
    opts.headers = headers;
    return fetch(path, opts);
  }

  function tokenNeeded(res) {
    if (res.status !== 401) return false;
    setStatus($('token-status'), token() ? 'the server refused this token' :
      'this server needs a token: enter it here', 'error');
    $('token').focus();
    return true;
  }

  function watchToken(reload) {
    const field = $('token');
    field.value = token();
    field.addEventListener('change', () => {
      try {
        if (field.value.trim()) sessionStorage.setItem(TOKEN_KEY, field.value.trim());
        else sessionStorage.removeItem(TOKEN_KEY);
      } catch (e) { /* storage off: the token lasts until the page is left */ }
      setStatus($('token-status'), '', '');
      reload();
    });
  }

  /* ---- talking to the API ---------------------------------------------- */

  function curlFor(path, body, accept) {
    const json = JSON.stringify(body).replace(/'/g, "'\\''");
    // the token itself stays out of the copied text
    return 'curl -s' + (accept ? ' -N -H \'Accept: ' + accept + '\'' : '') +
      (token() ? ' -H "Authorization: Bearer $GRANMIX_TOKEN"' : '') +
      ' -H \'Content-Type: application/json\' \\\n  -d \'' + json + '\' \\\n  ' +
      location.origin + path;
  }

  function setCurl(text) {
    state.curl = text;
    $('curl-text').textContent = text;
  }

  function setStatus(el, text, s) {
    el.textContent = text;
    el.dataset.state = s;
  }

  async function compute() {
    const main = $('mixture');
    resetProblems();
    const req = buildRequest();
    setCurl(curlFor('/v1/msd', req));
    setStatus($('status'), 'computing…', 'busy');
    const t0 = performance.now();
    let res;
    try {
      res = await api('/v1/msd', {
        method: 'POST',
        headers: { 'Content-Type': 'application/json', Accept: 'application/json' },
        body: JSON.stringify(req),
      });
    } catch (e) {
      clearResults();
      setStatus($('status'), 'the server cannot be reached: ' + e.message, 'error');
      return;
    }
    const doc = await res.json();
    if (!res.ok) {
      tokenNeeded(res);
      clearResults();
      const placed = showProblem(doc, main, $('problem'));
      setStatus($('status'), doc.title + (placed ? ' (see the marked fields)' : ''), 'error');
      return;
    }
    showResults(doc);
    setStatus($('status'), 'done in ' + Math.round(performance.now() - t0) + ' ms', 'done');
  }

  /* The sweep the sweep panel describes. */
  function buildSweep() {
    const quantity = $('sw-quantity').value;
    const base = buildRequest();
    if (quantity === 'msd') base.times = [value($('t-to'))];
    else delete base.times;
    const axis = { path: $('sw-path').value.trim(), spacing: $('sw-spacing').value };
    setIf(axis, 'from', value($('sw-from')));
    setIf(axis, 'to', value($('sw-to')));
    setIf(axis, 'points', value($('sw-points')));
    return { endpoint: quantity === 'msd' ? 'msd' : 'diffusion', base, axes: [axis] };
  }

  function sweepValue(response, k, quantity) {
    const sp = response.species[k];
    if (!sp) return null;
    if (quantity === 'msd') return sp.msd ? sp.msd[sp.msd.length - 1] : null;
    const v = sp[quantity];
    return v === undefined ? null : v;
  }

  function clearSweep() {
    if (state.sweepPlot) state.sweepPlot.destroy();
    state.sweepPlot = null;
    $('sweep-plot').replaceChildren();
  }

  /* What a swept parameter is called: its symbol, not its pointer. */
  function axisName(path) {
    const names = { '/restitution/normal': 'ε (normal restitution)',
      '/restitution/tangential': 'β (tangential restitution)', '/times/to': 't' };
    if (names[path]) return names[path];
    const m = /^\/species\/(\d+)\/(mass|diameter|density|inertia|T_tr|T_rot)$/.exec(path);
    if (!m) return path;
    const sym = { mass: 'm', diameter: 'σ', density: 'n', inertia: 'q', T_tr: 'T_tr(0)',
      T_rot: 'T_rot(0)' }[m[2]];
    const row = $('species-body').rows[Number(m[1])];
    const name = row ? row.querySelector('input').value : '';
    return sym + ' of species ' + (Number(m[1]) + 1) + (name ? ' (' + name + ')' : '');
  }

  function quantityName(quantity) {
    return { D: 'D (diffusion coefficient)', tau_v: 'τ_v (velocity correlation time)',
      T_tr: 'T_tr', T_rot: 'T_rot', msd: '⟨R²⟩ at t = ' + $('t-to').value }[quantity] || quantity;
  }

  function plotSweep(axis, names, ys, quantity, logX) {
    const el = $('sweep-plot');
    const flat = ys.flat().filter((v) => v !== null);
    const positive = flat.length > 0 && flat.every((v) => v > 0);
    /* log when the values are positive and span a decade or more */
    const logY = positive && Math.max(...flat) / Math.min(...flat) >= 10;
    el.dataset.logY = logY ? 'yes' : 'no';
    el.setAttribute('aria-label', 'chart: ' + quantityName(quantity) + ' against ' +
      axisName(axis.path) + (logY ? ', logarithmic scale' : ''));
    const order = axis.values.map((v, i) => i).sort((a, b) => axis.values[a] - axis.values[b]);
    const data = [order.map((i) => axis.values[i])];
    const series = [{ label: axisName(axis.path) }];
    names.forEach((name, k) => {
      data.push(order.map((i) => ys[k][i]));
      series.push({ label: name, stroke: COLORS[k % COLORS.length], width: 2,
        points: { show: true, size: 5 } });
    });
    const opts = {
      width: plotWidth(el),
      height: 340,
      scales: {
        x: logX ? { time: false, distr: 3, log: 10 } : { time: false },
        y: logY ? { distr: 3, log: 10 } : {},
      },
      axes: [{ label: axisName(axis.path), values: ticks },
        { label: quantityName(quantity), size: 70, values: ticks }],
      series,
    };
    if (state.sweepPlot) state.sweepPlot.destroy();
    el.replaceChildren();
    state.sweepPlot = new uPlot(opts, data, el);
  }

  /* Runs the sweep with NDJSON streaming: the chart grows point by point. */
  async function runSweep() {
    const panel = $('sweep');
    resetProblems();
    const sweep = buildSweep();
    const quantity = $('sw-quantity').value;
    setCurl(curlFor('/v1/sweep', sweep, 'application/x-ndjson'));
    const status = $('sweep-status');
    setStatus(status, 'starting…', 'busy');
    let res;
    try {
      res = await api('/v1/sweep', {
        method: 'POST',
        headers: { 'Content-Type': 'application/json', Accept: 'application/x-ndjson' },
        body: JSON.stringify(sweep),
      });
    } catch (e) {
      setStatus(status, 'the server cannot be reached: ' + e.message, 'error');
      return;
    }
    if (!res.ok) {
      tokenNeeded(res);
      const doc = await res.json();
      clearSweep();
      showProblem(doc, panel, $('sweep-problem'));
      setStatus(status, doc.title, 'error');
      return;
    }
    const names = sweep.base.species.map((sp, k) => sp.name || String(k + 1));
    let axis = null, ys = null, done = 0, failed = 0, firstError = null, meta = null;
    const logX = sweep.axes[0].spacing === 'log';
    const reader = res.body.getReader();
    const decoder = new TextDecoder();
    let buffer = '';
    const handle = (line) => {
      if (!line) return;
      const obj = JSON.parse(line);
      if (obj.axes) {
        axis = obj.axes[0];
        ys = names.map(() => axis.values.map(() => null));
      } else if (obj.meta) {
        meta = obj.meta;
      } else {
        done++;
        const i = obj.index[0];
        if (obj.response) {
          names.forEach((_, k) => { ys[k][i] = sweepValue(obj.response, k, quantity); });
        } else {
          failed++;
          if (!firstError) firstError = obj.error;
        }
      }
    };
    let last = 0;
    for (;;) {
      const { value: chunk, done: end } = await reader.read();
      if (chunk) buffer += decoder.decode(chunk, { stream: true });
      let nl;
      while ((nl = buffer.indexOf('\n')) >= 0) {
        handle(buffer.slice(0, nl));
        buffer = buffer.slice(nl + 1);
      }
      if (axis && (end || performance.now() - last > 100)) {
        last = performance.now();
        plotSweep(axis, names, ys, quantity, logX);
        setStatus(status, done + ' of ' + axis.values.length + ' points', 'busy');
      }
      if (end) break;
    }
    handle(buffer);
    let text = (meta ? meta.succeeded : done - failed) + ' of ' + (axis ? axis.values.length : 0) +
      ' points computed';
    if (failed && firstError) {
      text += '; ' + failed + ' failed, e.g. ' + firstError.title + ': ' + firstError.detail;
      /* the first failing point's fields are those of the base request */
      showProblem(firstError, $('mixture'), $('sweep-problem'));
    }
    setStatus(status, text, failed ? 'partial' : 'done');
  }

  async function copyCurl() {
    const text = state.curl;
    try {
      await navigator.clipboard.writeText(text);
      setStatus($('copy-status'), 'copied', 'done');
    } catch (e) {
      const range = document.createRange();
      range.selectNodeContents($('curl-text'));
      const sel = window.getSelection();
      sel.removeAllRanges();
      sel.addRange(range);
      const ok = document.execCommand && document.execCommand('copy');
      setStatus($('copy-status'), ok ? 'copied' : 'selected: press Ctrl+C', ok ? 'done' : 'error');
    }
  }

  /* ---- start ------------------------------------------------------------ */

  /* Gives every field outside the species table a slot for its errors. */
  function addErrorSlots() {
    document.querySelectorAll('label > [data-pointer]').forEach((field) => {
      if (field.parentElement.querySelector('.field-error')) return;
      const slot = document.createElement('div');
      slot.className = 'field-error';
      field.parentElement.append(slot);
    });
  }

  async function start() {
    addErrorSlots();
    $('add-species').addEventListener('click', () => {
      const n = $('species-body').rows.length;
      addSpecies({ name: 'species' + (n + 1), mass: 1, diameter: 1, density: 0.001, inertia: 0.4 });
    });
    $('compute').addEventListener('click', compute);
    $('check-sim').addEventListener('click', checkSimulation);
    $('run-sweep').addEventListener('click', runSweep);
    $('copy-curl').addEventListener('click', copyCurl);
    document.addEventListener('input', onEdit);
    window.addEventListener('resize', fitPlots);
    document.addEventListener('change', onEdit);
    $('sw-path').value = '/restitution/tangential';
    $('sw-from').value = '0.9';
    $('sw-to').value = '-0.99';
    $('sw-points').value = '40';
    watchToken(loadExample);
    await loadExample();
  }

  async function loadExample() {
    let example;
    try {
      const res = await api('/v1/example');
      if (tokenNeeded(res)) return;
      example = await res.json();
    } catch (e) {
      example = {
        species: [{ name: 'small', mass: 1, diameter: 1, density: 0.001, inertia: 0.4 }],
        restitution: { normal: 0.5, tangential: 0.5 },
        times: { from: 0.01, to: 1e6, points: 50, spacing: 'log' },
      };
    }
    fillForm(example);
    await compute();
  }

  document.addEventListener('DOMContentLoaded', start);
})();
