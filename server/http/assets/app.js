// bpmcal dashboard pages (docs/dashboard.md). One shell (index.html); the path picks the page:
// /campaigns, /campaigns/<id>, /pool, /jobs/<id>. Data comes from /api/... as JSON and stays
// live through /api/stream/... (Server-Sent Events, read with fetch so that the Authorization
// header can be sent; EventSource cannot send headers). The token lives in sessionStorage
// (typed in the header, or passed once as #token=... in the address, which never reaches the
// server). Actions are checked by the coordinator; the buttons only ask.
'use strict';
const $ = (sel, root) => (root || document).querySelector(sel);
const h = (tag, attrs, ...kids) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === 'onclick' || k === 'oninput' || k === 'onchange') e[k] = v;
    else e.setAttribute(k, v);
  }
  for (const k of kids.flat()) e.append(k instanceof Node ? k : document.createTextNode(String(k)));
  return e;
};
const num = (v, digits) => (v === null || v === undefined || !isFinite(v) ? '–'
                             : Number.isInteger(v) && Math.abs(v) < 1e6 ? String(v)
                             : Number(v).toPrecision(digits || 5));
const dur = (s) => {
  if (s === null || s === undefined || !isFinite(s)) return '–';
  if (s < 90) return `${Math.round(s)} s`;
  if (s < 5400) return `${Math.round(s / 60)} min`;
  return `${(s / 3600).toFixed(1)} h`;
};
const FINAL = new Set(['succeeded', 'failed', 'cancelled']);

// ---- token, requests, streams ----
const Token = {
  get: () => sessionStorage.getItem('bpmcal-token') || '',
  set: (t) => (t ? sessionStorage.setItem('bpmcal-token', t) : sessionStorage.removeItem('bpmcal-token')),
};
function headers() {
  const t = Token.get();
  return t ? { Authorization: 'Bearer ' + t } : {};
}
async function api(path, method) {
  const r = await fetch(path, { method: method || 'GET', headers: headers() });
  let body = null;
  try { body = await r.json(); } catch (e) { body = { error: r.statusText }; }
  return { status: r.status, ok: r.ok, body };
}
function toast(text, bad) {
  const t = $('#toast');
  t.textContent = text;
  t.className = bad ? 'shown bad' : 'shown';
  clearTimeout(toast.timer);
  toast.timer = setTimeout(() => (t.className = ''), 5000);
}
function setLive(state) {
  const l = $('#live');
  l.className = 'live ' + state;
  l.textContent = { live: '● live', offline: '○ offline', done: '● final', denied: '○ no access' }[state];
  document.body.dataset.live = state;
}

// Follows an event stream: onData(json) for every `data:` event. Reconnects after a drop
// unless the last data was final (isFinal) or access was refused.
function follow(path, onData, isFinal) {
  let last = null;
  const run = async () => {
    try {
      const r = await fetch(path, { headers: headers() });
      if (r.status === 401 || r.status === 403) {
        setLive('denied');
        const b = await r.json().catch(() => ({}));
        showDenied(r.status, b.error);
        return;
      }
      if (!r.ok || !r.body) throw new Error(r.statusText);
      setLive('live');
      const reader = r.body.getReader(), dec = new TextDecoder();
      let buf = '';
      for (;;) {
        const { value, done } = await reader.read();
        if (done) break;
        buf += dec.decode(value, { stream: true });
        let cut;
        while ((cut = buf.indexOf('\n\n')) >= 0) {
          const block = buf.slice(0, cut);
          buf = buf.slice(cut + 2);
          const data = block.split('\n').filter((l) => l.startsWith('data: '))
            .map((l) => l.slice(6)).join('\n');
          if (!data) continue;
          if (/^event: failure/m.test(block)) { toast(JSON.parse(data), true); continue; }
          last = JSON.parse(data);
          onData(last);
        }
      }
    } catch (e) {
      setLive('offline');
    }
    if (last && isFinal && isFinal(last)) { setLive('done'); return; }
    setLive('offline');
    setTimeout(run, 1500);
  };
  run();
}
function showDenied(status, why) {
  const main = $('#main');
  main.replaceChildren(h('div', { class: 'denied', id: 'denied' },
    h('h2', {}, status === 401 ? 'A token is needed' : 'This token may not read'),
    h('p', {}, why || ''), h('p', {}, 'Type the view or client token above.')));
}

// ---- campaigns list ----
function pageCampaigns() {
  document.title = 'Campaigns · bpmcal';
  const tbody = h('tbody');
  $('#main').replaceChildren(h('h1', {}, 'Campaigns'),
    h('table', { id: 'campaigns-table', class: 'grid-table' },
      h('thead', {}, h('tr', {}, ['id', 'name', 'state', 'progress', 'best objective', 'ETA',
                                   'updated'].map((c) => h('th', {}, c)))), tbody));
  follow('/api/stream/campaigns', (d) => {
    tbody.replaceChildren(...d.campaigns.map((c) => h('tr', { 'data-id': c.id },
      h('td', {}, h('a', { href: '/campaigns/' + c.id }, c.id)), h('td', {}, c.name),
      h('td', {}, h('span', { class: 'state ' + c.state }, c.state)),
      h('td', {}, progressBar(c.progress), ` ${c.trials} / ${c.planned_trials}`),
      h('td', { class: 'num best' }, num(c.best_objective)), h('td', {}, dur(c.eta_s)),
      h('td', {}, new Date(c.updated_ms).toLocaleString()))));
    if (!d.campaigns.length) tbody.append(h('tr', {}, h('td', { colspan: 7 }, 'No campaign yet.')));
  });
}
function progressBar(f) {
  const outer = h('span', { class: 'bar' }), inner = h('span', { class: 'fill' });
  inner.style.width = `${Math.round(100 * (f || 0))}%`;
  outer.append(inner);
  return outer;
}

// ---- one campaign ----
function freeParams(c) { return c.parameters.filter((p) => !p.fixed && !p.tied_to); }

function pageCampaign(id) {
  document.title = id + ' · bpmcal';
  const main = $('#main');
  const head = h('section', { id: 'campaign-head' });
  const actions = h('div', { class: 'actions' },
    ['pause', 'resume', 'cancel'].map((a) => h('button', { id: 'btn-' + a, onclick: () => act(id, a) }, a)),
    h('span', { id: 'action-result' }));
  const plots = h('section', { class: 'plots' });
  const table = h('section', { id: 'trials' });
  main.replaceChildren(head, actions, plots, table);
  const view = { sortKey: 'seq', sortUp: true, filter: '', state: '', data: null, selected: null };
  view.rerender = () => renderPlots(plots, view);
  follow('/api/stream/campaigns/' + encodeURIComponent(id), (d) => {
    view.data = d;
    renderHead(head, d);
    renderPlots(plots, view);
    renderTrials(table, view);
  }, (d) => FINAL.has(d.campaign.state));
}

async function act(id, what) {
  const r = await api(`/api/campaigns/${encodeURIComponent(id)}/${what}`, 'POST');
  const out = $('#action-result');
  out.textContent = r.ok ? `${what}: now ${r.body.state}` : `${what} refused (${r.status}): ${r.body.error}`;
  out.className = r.ok ? 'ok' : 'bad';
  out.dataset.status = r.status;
}

function renderHead(head, d) {
  const c = d.campaign;
  head.replaceChildren(
    h('h1', {}, c.name || c.id, ' ', h('span', { class: 'state ' + c.state, id: 'campaign-state' }, c.state)),
    h('dl', { class: 'facts' },
      h('dt', {}, 'id'), h('dd', {}, c.id),
      h('dt', {}, 'trials'), h('dd', { id: 'trial-count' }, `${c.trials} of ${c.planned_trials} planned (budget ${c.max_trials})`),
      h('dt', {}, 'best objective'), h('dd', { id: 'best-objective', class: 'num' }, num(c.best_objective, 6)),
      h('dt', {}, 'best trial'), h('dd', {}, c.best_trial_id || '–'),
      h('dt', {}, 'best parameters'), h('dd', {}, Object.entries(c.best).map(([k, v]) => `${k} = ${num(v)}`).join(', ') || '–'),
      h('dt', {}, 'objective'), h('dd', {}, `${c.objective_kind} · ${c.algorithm}`),
      h('dt', {}, 'penalised'), h('dd', {}, String(c.penalised)),
      h('dt', {}, 'ETA (budget)'), h('dd', {}, dur(c.eta_s)),
      h('dt', {}, 'stop reason'), h('dd', {}, c.stop_reason || c.error || '–')));
  for (const a of ['pause', 'resume', 'cancel']) {
    const b = $('#btn-' + a);
    if (b) b.disabled = FINAL.has(c.state);
  }
}

function renderPlots(box, view) {
  const d = view.data, c = d.campaign, done = d.trials.filter((t) => t.objective !== null);
  const objs = done.map((t) => t.objective);
  const lo = Math.min(...objs), hi = Math.max(...objs);
  const ylog = objs.length > 1 && lo > 0 && hi / lo > 100;
  const colors = done.map((t) => Plot.ramp(t.objective, lo, hi));
  const tips = done.map((t) => `t${t.seq}: ${num(t.objective)}`);
  box.replaceChildren();
  const card = (title, id) => {
    const f = h('figure', { class: 'card', id });
    f.append(h('figcaption', {}, title));
    box.append(f);
    return f;
  };
  // Objective per trial with the best-so-far line (Optuna's "history").
  Plot.chart(card('Objective per trial', 'plot-history'), {
    xlabel: 'trial', ylabel: 'objective', ylog, cls: 'history',
    series: [
      { kind: 'points', x: done.map((t) => t.seq), y: objs, cls: 'trials', colors, title: tips },
      { kind: 'step', x: d.trials.map((t) => t.seq), y: d.trials.map((t) => t.best_so_far),
        cls: 'best-so-far', color: '#d33', label: 'best so far' }],
  });
  // Best simulated curves over the experiment's mean ± std band.
  c.experiments.forEach((e, i) => {
    const best = d.best && d.best.curves.find((s) => s.experiment_id === e.id);
    const unit = e.kind === 'bed' ? ['strain', 'stress [Pa]'] : ['displacement [m]', 'force [N]'];
    const series = [
      { kind: 'band', x: e.x, y: e.x.map((_, k) => e.mean[k] - (e.std[k] || 0)),
        y2: e.x.map((_, k) => e.mean[k] + (e.std[k] || 0)), cls: 'exp-band', color: '#9bc', label: 'experiment ± std' },
      { kind: 'line', x: e.x, y: e.mean, cls: 'exp-mean', color: '#357' }];
    if (best) {
      // The replicates' spread (their std on the grid), when the experiment has replicates.
      if (best.std.some((v) => v > 0)) {
        series.push({ kind: 'band', x: best.x, y: best.x.map((_, k) => best.mean[k] - best.std[k]),
                      y2: best.x.map((_, k) => best.mean[k] + best.std[k]), cls: 'best-band', color: '#e99' });
      }
      series.push({ kind: 'line', x: best.x, y: best.mean, cls: 'best-curve', color: '#d33',
                    label: `best t${d.best.seq}` });
    }
    const sel = view.selected && view.selected.curves.find((s) => s.experiment_id === e.id);
    if (sel) {
      series.push({ kind: 'line', x: sel.x, y: sel.mean, cls: 'selected-curve', color: '#e90',
                    label: `t${view.selected.trial.seq} (selected)` });
    }
    Plot.chart(card(`${e.id}: best simulated curve`, 'plot-curves-' + i),
               { xlabel: unit[0], ylabel: unit[1], series, cls: 'curves' });
  });
  // Parameter traces and slices (objective against each free parameter).
  for (const p of freeParams(c)) {
    const vals = d.trials.map((t) => t.params[p.name]);
    Plot.chart(card(`${p.name} per trial`, 'plot-trace-' + p.name), {
      xlabel: 'trial', ylabel: p.name, ylog: p.scale === 'log', cls: 'trace',
      series: [{ kind: 'line', x: d.trials.map((t) => t.seq), y: vals, color: '#889' },
               { kind: 'points', x: d.trials.map((t) => t.seq), y: vals, cls: 'trace-points', r: 2.5, color: '#246' }],
    });
    Plot.chart(card(`slice: objective vs ${p.name}`, 'plot-slice-' + p.name), {
      xlabel: p.name, ylabel: 'objective', xlog: p.scale === 'log', ylog, cls: 'slice',
      series: [{ kind: 'points', x: done.map((t) => t.params[p.name]), y: objs, colors, title: tips, cls: 'slice-points' }],
    });
  }
  // Importance: how strongly the objective follows each free parameter, as |Spearman ρ| over
  // the finished trials (monotone dependence; not Optuna's fANOVA, which needs many trials).
  if (done.length >= 3) {
    const items = freeParams(c).map((p) => ({ name: p.name,
      value: Math.abs(Plot.spearman(done.map((t) => t.params[p.name]), objs)) }));
    items.sort((x, y) => (isFinite(y.value) ? y.value : -1) - (isFinite(x.value) ? x.value : -1));
    Plot.bars(card('Parameter importance (|Spearman ρ| with the objective)', 'plot-importance'), items);
  }
  // Parallel coordinates over the free parameters and the objective.
  const axes = freeParams(c).map((p) => ({ name: p.name, values: done.map((t) => t.params[p.name]), log: p.scale === 'log' }));
  axes.push({ name: 'objective', values: objs, log: ylog });
  Plot.parallel(card('Parallel coordinates', 'plot-parallel'), axes, colors, tips);
}

function renderTrials(box, view) {
  const d = view.data, c = d.campaign;
  const params = c.parameters.map((p) => p.name), exps = c.experiments.map((e) => e.id);
  const cols = [{ key: 'seq', get: (t) => t.seq }, { key: 'state', get: (t) => t.state },
    { key: 'objective', get: (t) => t.objective }]
    .concat(params.map((p) => ({ key: p, get: (t) => t.params[p] })))
    .concat(exps.map((e) => ({ key: 'r2_' + e, get: (t) => t.r2[e] })))
    .concat([{ key: 'wall_s', get: (t) => t.wall_s }]);
  const f = view.filter.trim().toLowerCase();
  let rows = d.trials.filter((t) => (!view.state || t.state === view.state) &&
    (!f || cols.some((col) => String(col.get(t)).toLowerCase().includes(f))));
  const col = cols.find((x) => x.key === view.sortKey) || cols[0];
  rows = rows.slice().sort((a, b) => {
    const x = col.get(a), y = col.get(b);
    const r = x === y ? 0 : x === null || x === undefined ? 1 : y === null || y === undefined ? -1 : x < y ? -1 : 1;
    return view.sortUp ? r : -r;
  });
  const bestId = d.best ? d.best.trial_id : '';
  // The toolbar is made once and kept, so typing in the filter never loses focus or caret.
  if (!view.toolbar) {
    const filter = h('input', { id: 'trials-filter', type: 'search', placeholder: 'filter rows' });
    filter.oninput = () => { view.filter = filter.value; renderTrials(box, view); };
    const state = h('select', { id: 'trials-state' }, ['', 'succeeded', 'penalised', 'running']
      .map((s) => h('option', { value: s }, s || 'any state')));
    state.onchange = () => { view.state = state.value; renderTrials(box, view); };
    view.csvButton = h('button', { id: 'csv' }, 'CSV');
    view.toolbar = h('div', { class: 'toolbar' }, filter, state, view.csvButton);
    view.heading = h('h2');
    view.table = h('table', { id: 'trials-table', class: 'grid-table' });
    box.replaceChildren(view.heading, view.toolbar, view.table);
  }
  view.csvButton.onclick = () => downloadCsv(c.id, cols, rows);
  const thead = h('tr', {}, cols.map((x) => h('th', {
    class: 'sortable' + (x.key === view.sortKey ? (view.sortUp ? ' up' : ' down') : ''), 'data-key': x.key,
    onclick: () => { view.sortUp = view.sortKey === x.key ? !view.sortUp : true; view.sortKey = x.key; renderTrials(box, view); },
  }, x.key)), h('th', {}, 'jobs'));
  const select = async (t) => {
    const r = await api(`/api/campaigns/${encodeURIComponent(c.id)}/trials/${t.seq}`);
    if (!r.ok) return toast(`trial ${t.seq}: ${r.body.error}`, true);
    view.selected = r.body;
    view.rerender();
    renderTrials(box, view);
  };
  const selSeq = view.selected ? view.selected.trial.seq : -1;
  const body = rows.map((t) => h('tr', { class: (t.id === bestId ? 'best ' : '') + (t.seq === selSeq ? 'selected ' : '') + t.state, 'data-seq': t.seq,
    title: 'click: show this trial\'s curves', onclick: (ev) => { if (ev.target.tagName !== 'A') select(t); } },
    cols.map((x) => { const v = x.get(t); return h('td', { class: typeof v === 'number' ? 'num' : '' }, typeof v === 'number' ? num(v, 6) : (v === null || v === undefined ? '–' : v)); }),
    h('td', {}, t.job_ids.map((j) => h('a', { href: '/jobs/' + j, class: 'job-link' }, j.replace('job-', '#'))))));
  view.heading.replaceChildren(`Trials (${rows.length} of ${d.trials.length})`,
                               h('small', {}, ' · click a row to draw its curves'));
  view.table.replaceChildren(h('thead', {}, thead), h('tbody', {}, body));
}

// The rows shown (filtered, sorted), with the columns of `bpmcal campaign export`'s trials.csv
// and numbers to 17 significant digits.
function downloadCsv(id, cols, rows) {
  const cell = (v) => (v === null || v === undefined ? '' : typeof v === 'number' ? Number(v).toPrecision(17).replace(/\.?0+(e|$)/, '$1') : String(v));
  const text = [cols.map((x) => x.key).join(',')].concat(rows.map((t) => cols.map((x) => cell(x.get(t))).join(','))).join('\n') + '\n';
  const a = h('a', { href: URL.createObjectURL(new Blob([text], { type: 'text/csv' })), download: `${id}-trials.csv` });
  document.body.append(a);
  a.click();
  a.remove();
}

// ---- pool ----
function pagePool() {
  document.title = 'Pool · bpmcal';
  const box = h('div');
  $('#main').replaceChildren(h('h1', {}, 'Pool'), box);
  follow('/api/stream/pool', (d) => {
    const q = d.queue;
    box.replaceChildren(
      h('p', {}, 'jobs/s (last 60 s): ', h('b', { id: 'jobs-per-s' }, num(d.jobs_per_s, 3)),
        ` · workers alive: `, h('b', { id: 'workers-alive' }, String(d.workers_alive))),
      h('h2', {}, 'Queue'),
      h('table', { id: 'queue-table', class: 'grid-table' },
        h('thead', {}, h('tr', {}, Object.keys(q).map((k) => h('th', {}, k)))),
        h('tbody', {}, h('tr', {}, Object.values(q).map((v) => h('td', { class: 'num' }, String(v)))))),
      h('h2', {}, 'Workers'),
      h('table', { id: 'workers-table', class: 'grid-table' },
        h('thead', {}, h('tr', {}, ['id', 'status', 'backend', 'device', 'threads', 'batch', 'running', 'last seen']
          .map((k) => h('th', {}, k)))),
        h('tbody', {}, d.workers.map((w) => h('tr', { 'data-id': w.id },
          h('td', {}, w.id), h('td', {}, h('span', { class: 'state ' + w.status }, w.status)), h('td', {}, w.backend),
          h('td', {}, w.device), h('td', { class: 'num' }, String(w.threads)), h('td', { class: 'num' }, String(w.max_batch)),
          h('td', {}, w.jobs.map((j) => h('a', { href: '/jobs/' + j.id }, `${j.id} ${Math.round(100 * j.fraction)}%`))),
          h('td', {}, new Date(w.last_seen_ms).toLocaleTimeString()))))));
  });
}

// ---- one job ----
function pageJob(id) {
  document.title = id + ' · bpmcal';
  const box = h('div');
  $('#main').replaceChildren(box);
  follow('/api/stream/jobs/' + encodeURIComponent(id), (d) => {
    const j = d.job, r = d.result;
    const parts = [h('h1', {}, `${j.id} `, h('span', { class: 'state ' + j.state, id: 'job-state' }, j.state)),
      h('dl', { class: 'facts' }, h('dt', {}, 'name'), h('dd', {}, j.name),
        h('dt', {}, 'campaign'), h('dd', {}, j.campaign_id ? h('a', { href: '/campaigns/' + j.campaign_id }, j.campaign_id) : '–'),
        h('dt', {}, 'attempts'), h('dd', {}, `${j.attempts} / ${j.max_attempts}`),
        h('dt', {}, 'worker'), h('dd', {}, j.worker_id || '–'),
        h('dt', {}, 'progress'), h('dd', {}, `${Math.round(100 * j.fraction)} %`),
        h('dt', {}, 'error'), h('dd', {}, j.error || '–'))];
    if (r) {
      // Force against displacement always (the objective of a single bead); stress against
      // strain as well when the run reports a stress (beds).
      const f1 = h('figure', { class: 'card', id: 'plot-job-curve' }, h('figcaption', {}, 'Piston force'));
      Plot.chart(f1, { xlabel: 'displacement [m]', ylabel: 'piston force [N]',
                       series: [{ kind: 'line', x: r.curve.displacement_m, y: r.curve.piston_force_n, cls: 'job-curve' }] });
      const plots = [f1];
      if (r.curve.stress_pa.some((v) => v !== 0)) {
        const fs = h('figure', { class: 'card', id: 'plot-job-stress' }, h('figcaption', {}, 'Stress'));
        Plot.chart(fs, { xlabel: 'strain', ylabel: 'stress [Pa]',
                         series: [{ kind: 'line', x: r.curve.strain, y: r.curve.stress_pa, cls: 'job-stress' }] });
        plots.push(fs);
      }
      const b = r.bond_stats, f2 = h('figure', { class: 'card', id: 'plot-bonds' }, h('figcaption', {}, 'Bond states'));
      Plot.chart(f2, { xlabel: 'displacement [m]', ylabel: 'bonds', cls: 'bonds', series: [
        { kind: 'line', x: b.displacement_m, y: b.intact, color: '#2a6', label: 'intact', cls: 'bonds-intact' },
        { kind: 'line', x: b.displacement_m, y: b.quasi_broken_compression, color: '#e90', label: 'quasi-broken (c)', cls: 'bonds-qbc' },
        { kind: 'line', x: b.displacement_m, y: b.quasi_broken_tension, color: '#a4c', label: 'quasi-broken (t)', cls: 'bonds-qbt' },
        { kind: 'line', x: b.displacement_m, y: b.removed, color: '#d33', label: 'removed', cls: 'bonds-removed' }] });
      const facts = h('dl', { class: 'facts', id: 'run-facts' }, Object.entries(r.facts).filter(([, v]) => typeof v !== 'object')
        .map(([k, v]) => [h('dt', {}, k), h('dd', {}, String(v))]).flat());
      parts.push(h('section', { class: 'plots' }, ...plots, f2), h('h2', {}, 'Run'), facts);
    }
    box.replaceChildren(...parts);
  }, (d) => FINAL.has(d.job.state));
}

// ---- start ----
function start() {
  const m = /#token=([^&]+)/.exec(location.hash);
  if (m) {
    Token.set(decodeURIComponent(m[1]));
    history.replaceState(null, '', location.pathname);
  }
  const input = $('#token');
  input.value = Token.get();
  $('#token-form').onsubmit = (e) => { e.preventDefault(); Token.set(input.value.trim()); location.reload(); };
  const p = location.pathname.split('/').filter(Boolean).map(decodeURIComponent);
  if (p[0] === 'campaigns' && p[1]) pageCampaign(p[1]);
  else if (p[0] === 'pool') pagePool();
  else if (p[0] === 'jobs' && p[1]) pageJob(p[1]);
  else pageCampaigns();
}
start();
