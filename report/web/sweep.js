// The sweep report page (docs/sweeps.md), built from the JSON block #remedi-sweep-data that
// `remedi sweep collect` writes: the pass rate per grid cell as heat maps over two axes
// (with the Wilson 95 % interval), each metric's distribution (dygraphs: the empirical CDF
// over the runs, one series per scenario) and the failed runs with links to their reports.
(function () {
  'use strict';
  var D = JSON.parse(document.getElementById('remedi-sweep-data').textContent);
  var S = D.sweep, runs = D.runs;
  function el(tag, attrs, children) {
    var e = document.createElement(tag);
    if (attrs) Object.keys(attrs).forEach(function (k) {
      if (k === 'text') e.textContent = attrs[k];
      else if (k === 'cls') e.className = attrs[k];
      else if (k.indexOf('data-') === 0) e.setAttribute(k, attrs[k]);
      else e[k] = attrs[k];
    });
    (children || []).forEach(function (c) { if (c) e.appendChild(typeof c === 'string' ? document.createTextNode(c) : c); });
    return e;
  }
  function num(v) {
    if (v === null || v === undefined || !isFinite(v)) return '—';
    var a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential(3);
    return String(Number(v.toPrecision(4)));
  }
  function pct(v) { return v === null || v === undefined ? '—' : (100 * v).toFixed(0) + ' %'; }
  function rateText(o) {
    if (o.pass_rate === null) return 'not run';
    return o.passed + '/' + o.finished + ' = ' + pct(o.pass_rate) + ' [' + pct(o.wilson95[0]) + ', ' + pct(o.wilson95[1]) + ']';
  }
  function colour(rate) {  // red (0) -> amber -> green (1)
    if (rate === null) return '#e0e4e8';
    return 'hsl(' + Math.round(120 * rate) + ', 65%, ' + (45 + 10 * (1 - Math.abs(rate - 0.5) * 2)) + '%)';
  }
  function section(id, title, sub) {
    var s = el('section', { cls: 'panel', id: 'panel-' + id, 'data-panel': id });
    s.appendChild(el('h2', null, [title, sub ? el('span', { cls: 'sub', text: sub }) : null]));
    document.getElementById('sweep').appendChild(s);
    return s;
  }

  // ---- header ----
  var allPass = S.finished > 0 && S.passed === S.finished;
  var top = document.getElementById('top');
  top.appendChild(el('span', { cls: 'badge ' + (allPass ? 'pass' : S.passed > 0 ? 'warn' : 'fail'), text: S.finished ? pct(S.pass_rate) : 'NOT RUN' }));
  top.appendChild(el('span', { cls: 'title' }, [el('b', { text: 'sweep ' + S.name }), el('span', { cls: 'desc', text: S.description || '' })]));
  var outcomes = Object.keys(S.outcomes).map(function (k) { return S.outcomes[k] + ' ' + k; }).join(', ');
  top.appendChild(el('span', { text: S.runs + ' runs: ' + outcomes + '; pass rate ' + rateText(S) + ' (Wilson 95 %)' }));

  // ---- heat maps: pass rate per cell over two axes, one map per value of the other axes ----
  var axes = S.cell_axes, hx = S.heatmap.x, hy = S.heatmap.y;
  var heat = section('heatmap', 'Pass rate per cell', 'passed/finished, Wilson 95 % interval');
  var maps = 0;
  function uniq(list) { var o = []; list.forEach(function (v) { if (o.indexOf(v) < 0) o.push(v); }); return o; }
  if (hx && hy) {
    var others = axes.filter(function (a) { return a !== hx && a !== hy; });
    var groups = {};
    S.cells.forEach(function (c) {
      var g = others.map(function (a) { return a + ' = ' + c.params[a]; }).join(', ');
      (groups[g] = groups[g] || []).push(c);
    });
    Object.keys(groups).forEach(function (g) {
      var cs = groups[g];
      var xs = uniq(cs.map(function (c) { return c.params[hx]; }));
      var ys = uniq(cs.map(function (c) { return c.params[hy]; }));
      var t = el('table', { cls: 'heat', 'data-heatmap': g || 'all' });
      var hr = el('tr', null, [el('th', { text: hy + ' \\ ' + hx })]);
      xs.forEach(function (x) { hr.appendChild(el('th', { text: x })); });
      t.appendChild(hr);
      ys.forEach(function (y) {
        var tr = el('tr', null, [el('th', { text: y })]);
        xs.forEach(function (x) {
          var c = cs.filter(function (c) { return c.params[hx] === x && c.params[hy] === y; })[0];
          var td = el('td', { cls: 'cellv', 'data-rate': c && c.pass_rate !== null ? c.pass_rate : '' });
          if (c) {
            td.style.background = colour(c.pass_rate);
            td.title = rateText(c);
            td.appendChild(document.createTextNode(c.finished ? c.passed + '/' + c.finished : '—'));
            if (c.finished) td.appendChild(el('span', { cls: 'ci', text: pct(c.wilson95[0]) + '–' + pct(c.wilson95[1]) }));
          }
          tr.appendChild(td);
        });
        t.appendChild(tr);
      });
      if (g) heat.appendChild(el('h2', { text: g }));
      heat.appendChild(t);
      ++maps;
    });
  }
  // Every cell as a row as well (with one axis, or none, this is the whole picture).
  var ct = el('table', { cls: 'cells' });
  var head = el('tr');
  axes.concat(['runs', 'pass rate (Wilson 95 %)']).forEach(function (h) { head.appendChild(el('th', { text: h })); });
  ct.appendChild(head);
  S.cells.forEach(function (c) {
    var tr = el('tr');
    axes.forEach(function (a) { tr.appendChild(el('td', { cls: 'mono', text: c.params[a] })); });
    tr.appendChild(el('td', { cls: 'num', text: String(c.runs) }));
    var td = el('td', { text: rateText(c) });
    td.style.borderLeft = '10px solid ' + colour(c.pass_rate);
    tr.appendChild(td);
    ct.appendChild(tr);
  });
  heat.appendChild(ct);
  heat.setAttribute('data-maps', String(maps));

  // ---- metric distributions: empirical CDF over the runs, one series per scenario ----
  var graphs = 0;
  if (S.metrics.length) {
    var ds = section('metrics', 'Metric distributions', 'empirical CDF over the finished runs; per cell min / median / p95 / max below');
    var grid = el('div', { cls: 'dist' });
    ds.appendChild(grid);
    var scen = uniq(runs.map(function (r) { return r.scenario; }));
    S.metrics.forEach(function (m) {
      var box = el('div', { cls: 'plot', 'data-metric': m });
      box.appendChild(el('div', { cls: 'ptitle', text: m }));
      var g = el('div', { cls: 'graph' });
      box.appendChild(g);
      grid.appendChild(box);
      var rows = [], points = 0;
      scen.forEach(function (s, k) {
        var v = runs.filter(function (r) { return r.scenario === s && r.metrics[m] !== null; })
          .map(function (r) { return r.metrics[m]; }).sort(function (a, b) { return a - b; });
        v.forEach(function (x, i) {
          var row = new Array(scen.length + 1).fill(null);
          row[0] = x;
          row[k + 1] = (i + 1) / v.length;
          rows.push(row);
          ++points;
        });
      });
      rows.sort(function (a, b) { return a[0] - b[0]; });
      box.setAttribute('data-points', String(points));
      if (!points) { g.appendChild(el('p', { text: 'no values' })); return; }
      if (rows.length === 1) rows.push(rows[0].slice());
      new Dygraph(g, rows, {
        labels: [m].concat(scen), stepPlot: true, connectSeparatedPoints: true, drawPoints: true,
        pointSize: 2, valueRange: [0, 1.02], ylabel: 'fraction of runs ≤ x', xlabel: m,
        legend: 'always', labelsSeparateLines: false
      });
      ++graphs;
    });
    var mt = el('table', { cls: 'cells' });
    var h = el('tr');
    axes.concat(['metric', 'n', 'min', 'median', 'p95', 'max']).forEach(function (x) { h.appendChild(el('th', { text: x })); });
    mt.appendChild(h);
    S.cells.forEach(function (c) {
      S.metrics.forEach(function (m) {
        var d = c.metrics[m], tr = el('tr');
        axes.forEach(function (a) { tr.appendChild(el('td', { cls: 'mono', text: c.params[a] })); });
        tr.appendChild(el('td', { text: m }));
        ['n', 'min', 'median', 'p95', 'max'].forEach(function (k) { tr.appendChild(el('td', { cls: 'num', text: k === 'n' ? String(d.n) : num(d[k]) })); });
        mt.appendChild(tr);
      });
    });
    ds.appendChild(mt);
  }

  // ---- failed runs ----
  var bad = runs.filter(function (r) { return r.passed === false; });
  var fs = section('failed', 'Failed runs', bad.length + ' of ' + S.finished + ' finished; replay one alone with remedi run DIR/runs/ID/scenario.yaml');
  if (bad.length) {
    var ft = el('table', { cls: 'failed' });
    var fh = el('tr');
    ['run', 'outcome', 'scenario', 'parameters', 'seed', 'message'].forEach(function (x) { fh.appendChild(el('th', { text: x })); });
    ft.appendChild(fh);
    bad.forEach(function (r) {
      var tr = el('tr', { 'data-run': r.id });
      var link = r.report ? el('a', { href: r.report, text: r.id }) : el('a', { href: 'runs/' + r.id + '/stderr.txt', text: r.id });
      tr.appendChild(el('td', null, [link]));
      tr.appendChild(el('td', { text: r.outcome }));
      tr.appendChild(el('td', { text: r.scenario }));
      tr.appendChild(el('td', { cls: 'mono', text: Object.keys(r.params).map(function (k) { return k + '=' + r.params[k]; }).join(' ') }));
      tr.appendChild(el('td', { text: r.seed }));
      tr.appendChild(el('td', { cls: 'mono', text: r.message || '' }));
      ft.appendChild(tr);
    });
    fs.appendChild(ft);
  } else {
    fs.appendChild(el('p', { text: 'none' }));
  }
  document.getElementById('foot').textContent = D.meta.generator + ' · sweep.csv and sweep.json beside this page';
  document.body.setAttribute('data-graphs', String(graphs));
  document.body.setAttribute('data-ready', '1');
})();
