// bpmcal dashboard plots: plain SVG written here (no plotting library, nothing to download;
// docs/dashboard.md "Choices"). Plot.chart draws lines, points and bands on linear or log axes;
// Plot.parallel draws parallel coordinates. Every element carries a class, so the browser test
// and the stylesheet can find it.
'use strict';
const Plot = (() => {
  const NS = 'http://www.w3.org/2000/svg';
  function el(name, attrs, parent) {
    const e = document.createElementNS(NS, name);
    for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
    if (parent) parent.appendChild(e);
    return e;
  }
  const finite = (v) => typeof v === 'number' && isFinite(v);

  // Round numbers for ticks: about `n` steps of 1, 2 or 5 x 10^k over [lo, hi].
  function niceTicks(lo, hi, n) {
    if (!(hi > lo)) return [lo];
    const raw = (hi - lo) / n, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) || 10 * mag;
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) {
      out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
    }
    return out;
  }
  function logTicks(lo, hi) {
    const out = [];
    for (let k = Math.floor(Math.log10(lo)); k <= Math.ceil(Math.log10(hi)); k++) {
      const v = Math.pow(10, k);
      if (v >= lo * (1 - 1e-12) && v <= hi * (1 + 1e-12)) out.push(v);
    }
    return out.length >= 2 ? out : [lo, hi];
  }
  function fmt(v) {
    if (v === 0) return '0';
    const a = Math.abs(v);
    if (a >= 1e4 || a < 1e-3) return v.toExponential(1).replace('e+', 'e');
    return String(Number(v.toPrecision(3)));
  }

  // An axis mapping: data -> pixels, with its ticks.
  function scale(values, lo, hi, log) {
    let vs = values.filter(finite);
    if (log) vs = vs.filter((v) => v > 0);
    let a = Math.min(...vs), b = Math.max(...vs);
    if (!vs.length) { a = log ? 1 : 0; b = log ? 10 : 1; }
    if (a === b) {
      const d = log ? 0 : (Math.abs(a) || 1) * 0.05;
      a = log ? a / 2 : a - d; b = log ? b * 2 : b + d;
    }
    const f = log ? Math.log10 : (v) => v;
    // 4 % of the range on either side, so that no point sits on the frame.
    const pad = (f(b) - f(a)) * 0.04;
    const fa = f(a) - pad, fb = f(b) + pad;
    const map = (v) => lo + (f(v) - fa) / (fb - fa) * (hi - lo);
    return { map, ticks: log ? logTicks(a, b) : niceTicks(a, b, 7), min: a, max: b, log };
  }

  // opts: {title, xlabel, ylabel, xlog, ylog, width, height, series: [{kind: 'line'|'points'|
  // 'step'|'band', x, y, y2 (band: upper), cls, label, color, title (per-point tooltips),
  // href (per-point links)}]}. Returns the <svg>.
  function chart(container, opts) {
    const W = opts.width || 460, H = opts.height || 280;
    const m = { l: 62, r: 12, t: opts.title ? 24 : 10, b: 42 };
    const svg = el('svg', { viewBox: `0 0 ${W} ${H}`, width: W, height: H,
                            class: 'plot ' + (opts.cls || '') });
    if (opts.title) el('text', { x: m.l, y: 16, class: 'plot-title' }, svg).textContent = opts.title;
    const xs = [], ys = [];
    for (const s of opts.series) {
      xs.push(...s.x);
      ys.push(...s.y);
      if (s.y2) ys.push(...s.y2);
    }
    const X = scale(xs, m.l, W - m.r, opts.xlog), Y = scale(ys, H - m.b, m.t, opts.ylog);
    const axes = el('g', { class: 'axes' }, svg);
    el('line', { x1: m.l, y1: H - m.b, x2: W - m.r, y2: H - m.b, class: 'axis' }, axes);
    el('line', { x1: m.l, y1: m.t, x2: m.l, y2: H - m.b, class: 'axis' }, axes);
    for (const t of X.ticks) {
      const x = X.map(t);
      el('line', { x1: x, y1: m.t, x2: x, y2: H - m.b, class: 'grid' }, axes);
      el('text', { x, y: H - m.b + 14, class: 'tick', 'text-anchor': 'middle' }, axes).textContent = fmt(t);
    }
    for (const t of Y.ticks) {
      const y = Y.map(t);
      el('line', { x1: m.l, y1: y, x2: W - m.r, y2: y, class: 'grid' }, axes);
      el('text', { x: m.l - 4, y: y + 4, class: 'tick', 'text-anchor': 'end' }, axes).textContent = fmt(t);
    }
    if (opts.xlabel) {
      el('text', { x: (m.l + W - m.r) / 2, y: H - 6, class: 'label', 'text-anchor': 'middle' }, axes)
        .textContent = opts.xlabel;
    }
    if (opts.ylabel) {
      el('text', { x: 12, y: (m.t + H - m.b) / 2, class: 'label', 'text-anchor': 'middle',
                   transform: `rotate(-90 12 ${(m.t + H - m.b) / 2})` }, axes).textContent = opts.ylabel;
    }
    const ok = (i, s) => finite(s.x[i]) && finite(s.y[i]) && (!opts.xlog || s.x[i] > 0) &&
                         (!opts.ylog || s.y[i] > 0);
    const legend = [];
    for (const s of opts.series) {
      const g = el('g', { class: 'series ' + (s.cls || '') }, svg);
      const idx = s.x.map((_, i) => i).filter((i) => ok(i, s));
      if (s.kind === 'band') {
        const up = idx.filter((i) => finite(s.y2[i]) && (!opts.ylog || s.y2[i] > 0));
        if (up.length) {
          const pts = up.map((i) => `${X.map(s.x[i])},${Y.map(s.y2[i])}`)
            .concat(up.slice().reverse().map((i) => `${X.map(s.x[i])},${Y.map(s.y[i])}`));
          el('polygon', { points: pts.join(' '), class: 'band', fill: s.color || '#88a' }, g);
        }
      } else if (s.kind === 'line' || s.kind === 'step') {
        let d = '';
        idx.forEach((i, k) => {
          const x = X.map(s.x[i]), y = Y.map(s.y[i]);
          if (k === 0) d += `M${x},${y}`;
          else if (s.kind === 'step') d += `H${x}V${y}`;
          else d += `L${x},${y}`;
        });
        if (d) el('path', { d, class: 'line', stroke: s.color || '#246' }, g);
      } else {
        for (const i of idx) {
          const c = el('circle', { cx: X.map(s.x[i]), cy: Y.map(s.y[i]), r: s.r || 3.5,
                                   class: 'point', fill: (s.colors && s.colors[i]) || s.color || '#246' }, g);
          if (s.title) el('title', {}, c).textContent = s.title[i];
        }
      }
      if (s.label) legend.push(s);
    }
    legend.forEach((s, k) => {
      const y = m.t + 12 + 14 * k;
      el('rect', { x: W - m.r - 120, y: y - 8, width: 10, height: 10, fill: s.color || '#246',
                   class: 'legend-key' }, svg);
      el('text', { x: W - m.r - 106, y: y + 1, class: 'legend' }, svg).textContent = s.label;
    });
    container.appendChild(svg);
    return svg;
  }

  // Parallel coordinates. axes: [{name, values (one per line), log}]; colors: one per line;
  // titles: tooltip per line.
  function parallel(container, axes, colors, titles) {
    const W = Math.max(460, 130 * axes.length), H = 280, m = { l: 40, r: 40, t: 24, b: 30 };
    const svg = el('svg', { viewBox: `0 0 ${W} ${H}`, width: W, height: H, class: 'plot parallel' });
    const step = axes.length > 1 ? (W - m.l - m.r) / (axes.length - 1) : 0;
    const scales = axes.map((a) => scale(a.values, H - m.b, m.t, a.log));
    const n = axes.length ? axes[0].values.length : 0;
    const lines = el('g', { class: 'series pc-lines' }, svg);
    for (let i = 0; i < n; i++) {
      let d = '', pen = 'M';
      axes.forEach((a, k) => {
        const v = a.values[i];
        if (!finite(v) || (a.log && v <= 0)) { pen = 'M'; return; }
        d += `${pen}${m.l + k * step},${scales[k].map(v)}`;
        pen = 'L';
      });
      if (!d) continue;
      const p = el('path', { d, class: 'pc-line', stroke: colors[i] || '#246' }, lines);
      if (titles) el('title', {}, p).textContent = titles[i];
    }
    axes.forEach((a, k) => {
      const x = m.l + k * step, g = el('g', { class: 'pc-axis' }, svg);
      el('line', { x1: x, y1: m.t, x2: x, y2: H - m.b, class: 'axis' }, g);
      el('text', { x, y: H - 10, class: 'label', 'text-anchor': 'middle' }, g).textContent = a.name;
      for (const t of [scales[k].min, scales[k].max]) {
        el('text', { x: x + 4, y: scales[k].map(t) + 4, class: 'tick' }, g).textContent = fmt(t);
      }
    });
    container.appendChild(svg);
    return svg;
  }

  // Colour of value v in [lo, hi]: blue (best, low) to yellow (worst, high).
  function ramp(v, lo, hi) {
    const t = hi > lo && finite(v) ? Math.min(1, Math.max(0, (v - lo) / (hi - lo))) : 0.5;
    const stops = [[48, 18, 120], [33, 145, 140], [250, 220, 36]];
    const s = t < 0.5 ? 0 : 1, u = t < 0.5 ? t * 2 : t * 2 - 1;
    const c = stops[s].map((a, j) => Math.round(a + (stops[s + 1][j] - a) * u));
    return `rgb(${c[0]},${c[1]},${c[2]})`;
  }

  // Horizontal bars: items [{name, value (0..1)}], widest first. Each bar carries data-value.
  function bars(container, items) {
    const W = 460, row = 22, H = 16 + row * items.length, l = 110, r = 50;
    const svg = el('svg', { viewBox: `0 0 ${W} ${H}`, width: W, height: H, class: 'plot bars' });
    items.forEach((it, k) => {
      const y = 8 + row * k, w = finite(it.value) ? it.value * (W - l - r) : 0;
      el('text', { x: l - 6, y: y + 13, class: 'label', 'text-anchor': 'end' }, svg).textContent = it.name;
      el('rect', { x: l, y, width: w, height: row - 6, class: 'bar', fill: '#357',
                   'data-name': it.name, 'data-value': it.value }, svg);
      el('text', { x: l + w + 4, y: y + 13, class: 'tick' }, svg).textContent = finite(it.value) ? it.value.toFixed(2) : '–';
    });
    container.appendChild(svg);
    return svg;
  }

  // Spearman's rank correlation of two equally long arrays (average ranks for ties); NaN when
  // either has no spread.
  function spearman(a, b) {
    const rank = (v) => {
      const idx = v.map((x, i) => i).sort((i, j) => v[i] - v[j]), r = new Array(v.length);
      for (let s = 0; s < idx.length;) {
        let e = s;
        while (e + 1 < idx.length && v[idx[e + 1]] === v[idx[s]]) e++;
        for (let k = s; k <= e; k++) r[idx[k]] = (s + e) / 2;
        s = e + 1;
      }
      return r;
    };
    const x = rank(a), y = rank(b), n = x.length;
    const mx = x.reduce((p, q) => p + q, 0) / n, my = y.reduce((p, q) => p + q, 0) / n;
    let sxy = 0, sxx = 0, syy = 0;
    for (let i = 0; i < n; i++) {
      sxy += (x[i] - mx) * (y[i] - my);
      sxx += (x[i] - mx) ** 2;
      syy += (y[i] - my) ** 2;
    }
    return sxx > 0 && syy > 0 ? sxy / Math.sqrt(sxx * syy) : NaN;
  }

  return { chart, parallel, bars, spearman, ramp, fmt };
})();
