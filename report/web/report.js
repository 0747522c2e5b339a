// The run report page (docs/report.md). Everything is built from the JSON block
// #remedi-data that `remedi report` writes; all panels share one time axis (zoom one plot,
// all follow) and one cursor (click a plot, the state band or an expectation, drag the
// slider, play; the video and the 3D replay follow it).
(function () {
  'use strict';
  var T_START = performance.now();
  var D = JSON.parse(document.getElementById('remedi-data').textContent);
  var meta = D.meta;
  var T_END = meta.t_end_ms / 1000;
  var DUR = Math.max(meta.duration || 0, T_END, 0.001);
  var S = { t: 0, lo: 0, hi: DUR, playing: false, speed: 1, selected: null, lastFrame: 0 };
  var graphs = [];        // every dygraph, the state band included: {g, box, cursor, focus}
  var cursorHooks = [];   // function (t, from)
  var readouts = [];      // function (t) -> [label, text]

  // ---- helpers ----
  function el(tag, attrs, children) {
    var e = document.createElement(tag);
    if (attrs) {
      Object.keys(attrs).forEach(function (k) {
        if (k === 'text') e.textContent = attrs[k];
        else if (k === 'cls') e.className = attrs[k];
        else if (k.indexOf('data-') === 0) e.setAttribute(k, attrs[k]);
        else e[k] = attrs[k];
      });
    }
    (children || []).forEach(function (c) { if (c) e.appendChild(typeof c === 'string' ? document.createTextNode(c) : c); });
    return e;
  }
  function clamp(v, lo, hi) { return Math.min(hi, Math.max(lo, v)); }
  function num(v, digits) {
    if (v === null || v === undefined || (typeof v === 'number' && !isFinite(v))) return '—';
    if (typeof v !== 'number') return String(v);
    var a = Math.abs(v);
    if (a !== 0 && (a < 1e-3 || a >= 1e6)) return v.toExponential((digits || 4) - 1);
    return String(Number(v.toPrecision(digits || 4)));
  }
  function withUnit(v, unit) {
    if (unit === 'rad' && typeof v === 'number') return num(v * 1000) + ' mrad';
    if (unit === 'm' && typeof v === 'number') return num(v * 1000) + ' mm';
    return num(v) + (unit ? ' ' + unit : '');
  }
  function tText(t) { return t.toFixed(3) + ' s'; }
  function section(id, title, sub) {
    var s = el('section', { cls: 'panel', id: 'panel-' + id, 'data-panel': id });
    s.appendChild(el('h2', null, [title, sub ? el('span', { cls: 'sub', text: sub }) : null]));
    return s;
  }
  // The first index i with a[i] > t, minus one: the sample at or before t.
  function before(a, t) {
    var lo = 0, hi = a.length;
    while (lo < hi) { var m = (lo + hi) >> 1; if (a[m] <= t) lo = m + 1; else hi = m; }
    return lo - 1;
  }

  // ---- series: delta-coded ms and values with null for gaps ----
  function decode(s) {
    var n = s.t.length, t = new Float64Array(n), y = new Float64Array(n), acc = 0, finite = 0;
    for (var i = 0; i < n; ++i) {
      acc += s.t[i];
      t[i] = acc / 1000;
      y[i] = s.y[i] === null ? NaN : s.y[i];
      if (s.y[i] !== null) ++finite;
    }
    return { t: t, y: y, finite: finite };
  }
  // dygraphs' native rows [t, y1, y2 ...]: the union of the series' times; null where a
  // series has no sample (connected across), NaN where it has a gap (drawn as one).
  function rowsOf(dec) {
    var times = [];
    dec.forEach(function (d) { for (var i = 0; i < d.t.length; ++i) times.push(d.t[i]); });
    times.sort(function (a, b) { return a - b; });
    var uniq = [];
    for (var i = 0; i < times.length; ++i) if (i === 0 || times[i] !== times[i - 1]) uniq.push(times[i]);
    var rows = uniq.map(function (t) { var r = new Array(dec.length + 1).fill(null); r[0] = t; return r; });
    dec.forEach(function (d, k) {
      var j = 0;
      for (var i = 0; i < d.t.length; ++i) {
        while (uniq[j] < d.t[i]) ++j;
        rows[j][k + 1] = d.y[i];
      }
    });
    if (rows.length === 0) rows.push([0].concat(dec.map(function () { return null; })));
    return rows;
  }

  // ---- the cursor and the shared time axis ----
  function setCursor(t, from) {
    t = clamp(t, 0, DUR);
    S.t = t;
    document.body.setAttribute('data-cursor', t.toFixed(3));
    cursorHooks.forEach(function (h) { h(t, from); });
  }
  function placeLine(x, line) {
    var area = x.g.getArea();
    var px = x.g.toDomXCoord(S.t);
    var vis = S.t >= S.lo && S.t <= S.hi;
    line.style.display = vis ? 'block' : 'none';
    line.style.left = (px + x.offsetX) + 'px';
    line.style.top = (area.y + x.offsetY) + 'px';
    line.style.height = area.h + 'px';
  }
  function placeCursor(x) {
    placeLine(x, x.cursor);
  }
  cursorHooks.push(function () { graphs.forEach(placeCursor); });
  var syncing = false;
  function setRange(lo, hi, from) {
    if (!(hi > lo)) { lo = 0; hi = DUR; }
    S.lo = lo; S.hi = hi;
    syncing = true;
    graphs.forEach(function (x) {
      if (x.g !== from) x.g.updateOptions({ dateWindow: [lo, hi] });
      placeCursor(x);
    });
    syncing = false;
  }
  function redrawAll() {
    syncing = true;
    graphs.forEach(function (x) { x.g.updateOptions({ dateWindow: [S.lo, S.hi] }); placeCursor(x); });
    syncing = false;
  }
  function commonOptions(extra) {
    var o = {
      dateWindow: [S.lo, S.hi],
      connectSeparatedPoints: true,
      axes: { y: { axisLabelWidth: 58 }, x: { axisLabelFormatter: function (v) { return num(v, 4); } } },
      rightGap: 8,
      strokeWidth: 1.2,
      legend: 'always',
      labelsSeparateLines: false,
      // The click's own x (dygraphs passes the nearest point's, a bucket away).
      clickCallback: function (e) { setCursor(this.toDataXCoord(this.eventToDomCoords(e)[0]), 'plot'); },
      zoomCallback: function (lo, hi) { if (!syncing) setRange(lo, hi, null); },
      drawCallback: function (g, initial) {
        if (initial || syncing) return;
        var r = g.xAxisRange();
        if (Math.abs(r[0] - S.lo) > 1e-9 || Math.abs(r[1] - S.hi) > 1e-9) setRange(r[0], r[1], g);
      }
    };
    Object.keys(extra).forEach(function (k) { o[k] = extra[k]; });
    return o;
  }
  // The cursor line lives beside the graph in a positioned wrapper: no layout is read here
  // (reading offsets after each plot would lay the page out once per plot).
  function attach(g, wrap, widthOf) {
    var x = { g: g, box: wrap, cursor: el('div', { cls: 'cursor' }), offsetX: 0, offsetY: 0, widthOf: widthOf };
    wrap.appendChild(x.cursor);
    graphs.push(x);
    placeCursor(x);
    return x;
  }

  // ---- plots ----
  var dashed = (window.Dygraph && Dygraph.DASHED_LINE) || [7, 3];
  function makePlot(parent, plot, height, widthOf) {
    var dec = plot.series.map(decode);
    var finite = dec.reduce(function (a, d) { return a + d.finite; }, 0);
    var box = el('div', { cls: 'plot', 'data-plot': plot.id, 'data-points': String(finite),
                          'data-series': String(plot.series.length) });
    box.appendChild(el('div', { cls: 'ptitle' }, [el('span', { text: plot.title }), el('span', { text: '[' + plot.unit + ']' })]));
    var legend = el('div', { cls: 'legend' });
    var graph = el('div', { cls: 'graph' });
    var wrap = sizedWrap(graph, widthOf(), height);
    box.appendChild(legend);
    box.appendChild(wrap);
    parent.appendChild(box);
    plot.decoded = dec;
    var series = {};
    plot.series.forEach(function (s) {
      series[s.label] = { color: s.color, strokePattern: s.dashed ? dashed : null };
      if (s.width) series[s.label].strokeWidth = s.width;
    });
    // The y range covers the data and, for force and torque, the limits drawn with it.
    var lo = Infinity, hi = -Infinity;
    dec.forEach(function (d) { for (var i = 0; i < d.y.length; ++i) if (isFinite(d.y[i])) { lo = Math.min(lo, d.y[i]); hi = Math.max(hi, d.y[i]); } });
    if (plot.fit_lines) plot.lines.forEach(function (l) { lo = Math.min(lo, l.y); hi = Math.max(hi, l.y); });
    if (!isFinite(lo)) { lo = -1; hi = 1; }
    if (hi - lo < 1e-9) { lo -= 0.5 + Math.abs(lo) * 0.05; hi += 0.5 + Math.abs(hi) * 0.05; }
    var pad = (hi - lo) * 0.06;
    pendingGraphs.push(function () {
    var g = new Dygraph(graph, rowsOf(dec), commonOptions({
      labels: ['t'].concat(plot.series.map(function (s) { return s.label; })),
      series: series,
      colors: plot.series.map(function (s) { return s.color; }),
      labelsDiv: legend,
      width: widthOf(),
      height: height,
      valueRange: [lo - pad, hi + pad],
      underlayCallback: function (ctx, area, gr) {
        shadeSelection(ctx, area, gr);
        plot.lines.forEach(function (l) {
          var y = gr.toDomYCoord(l.y);
          if (y < area.y || y > area.y + area.h) return;
          ctx.save();
          ctx.strokeStyle = l.color; ctx.lineWidth = 1; ctx.setLineDash([5, 4]);
          ctx.beginPath(); ctx.moveTo(area.x, y); ctx.lineTo(area.x + area.w, y); ctx.stroke();
          if (l.label) { ctx.fillStyle = l.color; ctx.font = '10px sans-serif'; ctx.fillText(l.label, area.x + 4, y - area.y < 12 ? y + 11 : y - 3); }
          ctx.restore();
        });
      }
    }));
    attach(g, wrap, widthOf);
    });
    return box;
  }
  // The graphs are made once every panel is in place, each in a box of fixed size that
  // contains its layout: making one lays out only that box, not the whole page again.
  var pendingGraphs = [];
  function sizedWrap(graph, w, h) {
    var wrap = el('div', { cls: 'gwrap' }, [graph]);
    wrap.style.width = w + 'px';
    wrap.style.height = h + 'px';
    return wrap;
  }
  function makePendingGraphs() { pendingGraphs.forEach(function (f) { f(); }); pendingGraphs = []; }
  function shadeSelection(ctx, area, g) {
    if (!S.selected) return;
    var a = g.toDomXCoord(S.selected.from), b = g.toDomXCoord(S.selected.to);
    if (S.selected.to - S.selected.from < 1e-6) { a -= 1.5; b += 1.5; }
    ctx.save();
    ctx.fillStyle = S.selected.passed ? 'rgba(46,125,50,0.10)' : 'rgba(229,57,53,0.13)';
    ctx.fillRect(Math.max(a, area.x), area.y, Math.min(b, area.x + area.w) - Math.max(a, area.x), area.h);
    ctx.restore();
  }
  function plotsOf(panel) { return D.plots.filter(function (p) { return p.panel === panel; }); }
  function seriesValue(plotId, k, t) {
    var p = D.plots.filter(function (q) { return q.id === plotId; })[0];
    if (!p || !p.decoded || !p.decoded[k]) return NaN;
    var d = p.decoded[k], i = before(d.t, t);
    return i < 0 ? NaN : d.y[i];
  }

  // ---- header ----
  var verdict = !D.summary.finished ? ['NOT FINISHED', 'warn'] : D.summary.interrupted ? ['INTERRUPTED', 'warn']
    : D.summary.passed ? ['PASSED', 'pass'] : ['FAILED', 'fail'];
  var top = document.getElementById('top');
  var playBtn = el('button', { text: '▶ play', title: 'play / pause (space)' });
  var slider = el('input', { type: 'range', min: '0', max: String(DUR), step: '0.001', value: '0' });
  var timeText = el('span', { cls: 'time', text: tText(0) });
  var speedSel = el('select', { title: 'playback speed' });
  [0.1, 0.25, 0.5, 1, 2, 4, 10].forEach(function (v) { var o = el('option', { value: String(v), text: v + '×' }); if (v === 1) o.selected = true; speedSel.appendChild(o); });
  var unzoom = el('button', { text: 'whole run', title: 'zoom out to the whole run (double-click a plot)' });
  var playButtons = [playBtn];
  top.appendChild(el('span', { cls: 'badge ' + verdict[1], text: verdict[0], id: 'verdict' }));
  top.appendChild(el('div', { cls: 'title' }, [el('b', { text: meta.name }), el('span', { cls: 'desc', text: meta.description || '' })]));
  top.appendChild(el('div', { cls: 'transport' }, [playBtn, slider, timeText, speedSel, unzoom]));
  slider.addEventListener('input', function () { setCursor(parseFloat(slider.value), 'slider'); });
  speedSel.addEventListener('change', function () { S.speed = parseFloat(speedSel.value); if (video) video.playbackRate = S.speed; });
  unzoom.addEventListener('click', function () { setRange(0, DUR, null); });
  cursorHooks.push(function (t, from) { if (from !== 'slider') slider.value = String(t); timeText.textContent = tText(t); });

  var plotsCol = document.getElementById('col-plots');
  var side = document.getElementById('col-side');
  // Plot widths from the column's, read once (and again on resize): panels pad 10 px a side.
  var colWidth = 0;
  function measure() { colWidth = Math.max(300, plotsCol.clientWidth - 22); }
  measure();
  function fullWidth() { return colWidth; }
  function halfWidth() { return Math.floor((colWidth - 12) / 2); }

  // ---- 1. verdict and expectations ----
  (function () {
    var s = section('verdict', 'Verdict and expectations');
    var sm = D.summary, exps = D.expectations.slice();
    var failed = exps.filter(function (e) { return !e.passed; });
    var line = el('p', { cls: 'verdict-line' });
    line.appendChild(document.createTextNode(verdict[0] + ': ' + (exps.length - failed.length) + ' of ' + exps.length + ' expectations hold.'));
    if (sm.divergence) line.appendChild(el('span', { cls: 'alert', text: 'The simulation diverged at ' + num(sm.divergence.t_s) + ' s (' + sm.divergence.kind + '): ' + sm.divergence.message }));
    if (sm.interrupted) line.appendChild(el('span', { cls: 'alert', text: 'Interrupted at ' + num(sm.sim_time_s) + ' s: expectations not judged.' }));
    if (!sm.finished) line.appendChild(el('span', { cls: 'alert', text: 'The run did not finish (summary.json is its placeholder): the log ends at ' + tText(T_END) + '.' }));
    if (sm.hal_lockstep_broken) line.appendChild(el('span', { cls: 'alert', text: 'Lockstep broken: ' + (sm.hal_lockstep_error || '') }));
    (sm.output_errors || []).forEach(function (e) { line.appendChild(el('span', { cls: 'alert', text: 'Output lost: ' + e })); });
    s.appendChild(line);
    var m = sm.metrics || {};
    s.appendChild(el('p', { cls: 'figures', text: [
      'scenario ' + (sm.source || meta.name), 'seed ' + sm.seed, meta.pc_side,
      num(sm.sim_time_s) + ' s simulated in ' + num(sm.wall_time_s) + ' s (' + num(sm.realtime_factor, 3) + '× real time)',
      meta.rows + ' log rows' + (m.decimate > 1 ? ' (every ' + m.decimate + ' ticks)' : ''),
      sm.rccs ? 'RCCS refused ' + sm.rccs.refused : null,
      m.hal_errors ? m.hal_errors + ' HAL errors' : null
    ].filter(Boolean).join(' · ') }));
    // Failed first, the earliest failure on top; the others in the file's order.
    exps.sort(function (a, b) {
      if (a.passed !== b.passed) return a.passed ? 1 : -1;
      if (!a.passed) {
        var fa = a.focus === null ? Infinity : a.focus, fb = b.focus === null ? Infinity : b.focus;
        if (fa !== fb) return fa - fb;
      }
      return a.index - b.index;
    });
    var table = el('table', { id: 'expectations', 'data-rows': String(exps.length), 'data-failed': String(failed.length) });
    table.appendChild(el('colgroup', null, ['c-st', 'c-name', 'c-val', 'c-lim', 'c-win', 'c-at', 'c-det'].map(function (c) { return el('col', { cls: c }); })));
    table.appendChild(el('tr', null, ['', 'expectation', 'value', 'limit', 'window', 'at', 'detail'].map(function (h) { return el('th', { text: h }); })));
    exps.forEach(function (e) {
      var limit = typeof e.limit === 'string' ? "'" + e.limit + "'" : withUnit(e.limit, e.unit);
      var tr = el('tr', { cls: e.passed ? 'pass' : 'fail', 'data-index': String(e.index),
                          'data-focus': e.focus === null ? '' : String(e.focus) }, [
        el('td', null, [el('span', { cls: 'st', text: e.passed ? 'PASS' : 'FAIL' })]),
        el('td', { text: e.name }),
        el('td', { cls: 'num', text: withUnit(e.value, e.unit) }),
        el('td', { cls: typeof e.limit === 'string' ? '' : 'num', text: limit }),
        el('td', { text: e.window }),
        el('td', { cls: 'num', text: e.focus === null ? '—' : tText(e.focus) }),
        el('td', { text: e.detail || '' })
      ]);
      tr.addEventListener('click', function () { select(e, tr, false); });
      e.row = tr;
      table.appendChild(tr);
    });
    s.appendChild(table);
    plotsCol.appendChild(s);
    D.sortedExpectations = exps;
  })();
  function select(e, tr, zoom) {
    Array.prototype.forEach.call(document.querySelectorAll('#expectations tr.selected'), function (r) { r.classList.remove('selected'); });
    tr.classList.add('selected');
    S.selected = { from: e.from, to: e.to, passed: e.passed };
    if (e.focus !== null && zoom) {
      var w = Math.max(1, 0.1 * DUR);
      setRange(Math.max(0, e.focus - w), Math.min(DUR, e.focus + w), null);  // redraws all
    } else {
      redrawAll();  // the window's shading
    }
    if (e.focus !== null) setCursor(e.focus, 'expectation');
  }

  // ---- 2. the state band ----
  var STATE_COLORS = {
    'Startup': '#b0bec5', 'Active.WaitForArmUnsecure': '#fff59d', 'Active.Homing': '#bcaaa4',
    'Active.RestMode': '#90a4ae', 'Active.GoToInitPose': '#ffcc80', 'Active.HoldPose': '#a5d6a7',
    'Active.HandLead': '#ce93d8', 'Active.ToolChange': '#f48fb1', 'Active.RemoteExamination': '#81d4fa',
    'Active.Parking': '#d7ccc8', 'Shutdown': '#616161', 'Failure': '#e53935', 'JointLevel': '#9fa8da'
  };
  var SPARE = ['#80cbc4', '#e6ee9c', '#ffab91', '#b39ddb', '#c5e1a5', '#ef9a9a', '#b2ebf2'];
  function stateColor(name, i) { return STATE_COLORS[name] || SPARE[i % SPARE.length]; }
  function laneRuns(lane) {
    // [start, end, value] from the run starts.
    var out = [];
    for (var i = 0; i < lane.runs.length; ++i) {
      var a = lane.runs[i][0] / 1000, b = i + 1 < lane.runs.length ? lane.runs[i + 1][0] / 1000 : T_END;
      out.push([a, Math.max(b, a + 0.0005), lane.runs[i][1]]);
    }
    return out;
  }
  function laneAt(lane, t) {
    var runs = lane.decoded, lo = 0, hi = runs.length;
    while (lo < hi) { var m = (lo + hi) >> 1; if (runs[m][0] <= t) lo = m + 1; else hi = m; }
    return lo > 0 ? runs[lo - 1][2] : null;
  }
  (function () {
    var s = section('state', "Decision maker's state", 'pedal, coupling and the latched fault below it');
    var lanes = D.lanes;
    lanes.forEach(function (l) { l.decoded = laneRuns(l); });
    var stateLane = lanes.filter(function (l) { return l.name === 'state'; })[0];
    var names = stateLane ? stateLane.names : [];
    s.setAttribute('data-states', names.join('|'));
    s.setAttribute('data-lanes', lanes.map(function (l) { return l.name; }).join('|'));
    // Rows from the top: the state twice as tall as the others.
    var rowsOfLane = lanes.map(function (l) { return l.name === 'state' ? 2 : 1; });
    var total = rowsOfLane.reduce(function (a, b) { return a + b; }, 0);
    var box = el('div', { cls: 'band', 'data-plot': 'state_band', 'data-points': String(lanes.reduce(function (a, l) { return a + l.runs.length; }, 0)) });
    var graph = el('div', { cls: 'graph' });
    var bandHeight = 26 + 15 * total;
    var wrap = sizedWrap(graph, fullWidth(), bandHeight);
    box.appendChild(wrap);
    s.appendChild(box);
    var chips = el('div', { cls: 'legend-chips', id: 'state-legend' });
    names.forEach(function (n, i) { chips.appendChild(el('span', { 'data-state': n }, [el('i', { style: '' }), n])); chips.lastChild.firstChild.style.background = stateColor(n, i); });
    var faultLane = lanes.filter(function (l) { return l.name === 'fault'; })[0];
    if (faultLane) faultLane.names.forEach(function (n) { if (n) chips.appendChild(el('span', { 'data-fault': n }, [el('i'), 'fault ' + n])); if (n) chips.lastChild.firstChild.style.background = '#c62828'; });
    s.appendChild(chips);
    plotsCol.appendChild(s);
    pendingGraphs.push(function () {
    var g = new Dygraph(graph, [[0, 0], [DUR, 0]], commonOptions({
      labels: ['t', 'band'], colors: ['rgba(0,0,0,0)'], strokeWidth: 0, drawPoints: false,
      width: fullWidth(), height: bandHeight, valueRange: [0, total], legend: 'never', highlightCircleSize: 0,
      axes: { y: { axisLabelWidth: 58, drawGrid: false, axisLabelFormatter: function () { return ''; } },
              x: { axisLabelFormatter: function (v) { return num(v, 4); } } },
      underlayCallback: function (ctx, area, gr) {
        var yUnit = area.h / total, row = 0;
        ctx.save();
        ctx.font = '10px sans-serif';
        ctx.textBaseline = 'middle';
        lanes.forEach(function (l, li) {
          var h = rowsOfLane[li] * yUnit, y0 = area.y + row * yUnit;
          row += rowsOfLane[li];
          ctx.textAlign = 'left';
          l.decoded.forEach(function (r) {
            if (r[1] < S.lo || r[0] > S.hi) return;
            var xa = Math.max(area.x, gr.toDomXCoord(r[0])), xb = Math.min(area.x + area.w, gr.toDomXCoord(r[1]));
            var v = r[2], color;
            if (l.text) {
              var name = l.names[v];
              if (l.name === 'fault') { if (!name) return; color = '#c62828'; } else color = stateColor(name, v);
            } else {
              if (v === null) return;
              if (v < 0.5) return;
              color = l.name === 'estop' ? '#c62828' : l.name === 'brakes' ? '#8d6e63' : '#43a047';
            }
            ctx.fillStyle = color;
            ctx.fillRect(xa, y0 + 1, Math.max(1, xb - xa), h - 2);
            if (l.text && xb - xa > 40) {
              var label = l.names[v];
              ctx.fillStyle = l.name === 'fault' || label === 'Failure' || label === 'Shutdown' ? '#fff' : '#1d232a';
              var w = ctx.measureText(label).width;
              if (w > xb - xa - 6) label = label.replace('Active.', '');
              ctx.save(); ctx.beginPath(); ctx.rect(xa, y0, xb - xa, h); ctx.clip();
              ctx.fillText(label, xa + 3, y0 + h / 2);
              ctx.restore();
            }
          });
          ctx.strokeStyle = '#e3e7eb';
          ctx.beginPath(); ctx.moveTo(area.x, y0 + h); ctx.lineTo(area.x + area.w, y0 + h); ctx.stroke();
        });
        shadeSelection(ctx, area, gr);
        ctx.restore();
      }
    }));
    attach(g, wrap, fullWidth);
    // Lane names left of the band (dygraphs clips its underlay to the plot area).
    var area = g.getArea(), yUnit = area.h / total, row = 0;
    lanes.forEach(function (l, li) {
      var h = rowsOfLane[li] * yUnit;
      wrap.appendChild(el('div', { cls: 'lane-label', text: l.label, style: 'top:' + (area.y + row * yUnit) + 'px;height:' + h + 'px;line-height:' + h + 'px;width:' + (area.x - 4) + 'px' }));
      row += rowsOfLane[li];
    });
    graph.title = 'click: move the cursor; drag: zoom';
    graph.addEventListener('mousemove', function (ev) {
      var r = graph.getBoundingClientRect();
      var t = g.toDataXCoord(ev.clientX - r.left);
      graph.title = tText(t) + ': ' + lanes.map(function (l) {
        var v = laneAt(l, t);
        return l.label + ' ' + (l.text ? (l.names[v] || '—') : (v === null ? '—' : v));
      }).join(', ');
    });
    });
    lanes.forEach(function (l) {
      readouts.push(function (t) {
        var v = laneAt(l, t);
        return [l.label, l.text ? (l.names[v] || '—') : (v === null ? '—' : String(v))];
      });
    });
  })();

  // ---- 3-6. plot panels ----
  var PANELS = {
    force: ['Contact force', 'ground truth fc (the tissue on the probe) and the processed F/T f, S0'],
    tip: ['Probe tip', 'x_d (reference), x_sd (after the admittance) and measured (FK of q), S0'],
    joints: ['Joints', 'following error qd - q and torque against its limit'],
    teleop: ['Teleoperation', 'the doctor\'s dummy probe and the force rendered on it']
  };
  ['force', 'tip', 'joints', 'teleop'].forEach(function (name) {
    var plots = plotsOf(name);
    if (!plots.length && name !== 'teleop') return;
    if (name === 'teleop' && !meta.has_master) return;
    var s = section(name, PANELS[name][0], PANELS[name][1]);
    plotsCol.appendChild(s);
    if (name === 'joints') {
      var grid = el('div', { cls: 'grid2' });
      s.appendChild(grid);
      plots.forEach(function (p) { makePlot(grid, p, 105, halfWidth); });
    } else {
      plots.forEach(function (p) { makePlot(s, p, p.id === 'force' || p.id === 'tip_error' ? 170 : 150, fullWidth); });
    }
    if (name === 'teleop') teleopFigures(s);
  });
  makePendingGraphs();
  function teleopFigures(s) {
    var tel = D.summary.teleop || {}, cfg = D.teleop_config || {};
    var rows = [];
    Object.keys(cfg).forEach(function (k) { rows.push(['master.' + k, cfg[k]]); });
    Object.keys(tel).forEach(function (k) {
      var v = tel[k];
      if (v && typeof v === 'object' && !Array.isArray(v)) Object.keys(v).forEach(function (kk) { rows.push([k + '.' + kk, v[kk]]); });
      else rows.push([k, Array.isArray(v) ? v.map(function (x) { return num(x); }).join(', ') : v]);
    });
    var t = el('table', { id: 'teleop-figures', 'data-rows': String(rows.length) });
    t.appendChild(el('tr', null, [el('th', { text: 'channel figures (summary.json teleop)' }), el('th', { text: '' })]));
    rows.forEach(function (r) { t.appendChild(el('tr', null, [el('td', { text: r[0] }), el('td', { cls: 'num', text: typeof r[1] === 'number' ? num(r[1]) : String(r[1]) })])); });
    s.appendChild(t);
  }
  [['force', 0, '|fc|', 'N'], ['force', 1, '|f|', 'N'], ['indent', 0, 'indentation', 'mm'],
   ['tip_error', 0, '|tip - x_sd|', 'mm'], ['orientation', 0, 'orientation error', 'deg']].forEach(function (r) {
    if (!D.plots.some(function (p) { return p.id === r[0] && p.series[r[1]]; })) return;
    readouts.push(function (t) { return [r[2], num(seriesValue(r[0], r[1], t)) + ' ' + r[3]]; });
  });

  // ---- 8. the 3D replay (side column, on top) ----
  var replay = null;
  (function () {
    var sc = D.scene, fr = sc.frames;
    var s = section('replay', '3D replay', fr.count + ' frames at ' + num(fr.fps, 3) + ' Hz, poses from MuJoCo\'s kinematics of q');
    s.setAttribute('data-frames', String(fr.count));
    var view = el('div', { id: 'replay-view' });
    s.appendChild(view);
    var playBtn2 = el('button', { text: '▶', title: 'play / pause' });
    var slider2 = el('input', { type: 'range', min: '0', max: String(DUR), step: '0.001', value: '0' });
    var resetBtn = el('button', { text: 'view', title: 'back to the scene camera' });
    s.appendChild(el('div', { cls: 'ctrl' }, [playBtn2, slider2, resetBtn]));
    s.appendChild(el('div', { cls: 'hint', text: 'drag: orbit · right-drag or shift-drag: pan · wheel: zoom · double-click: scene camera' }));
    side.appendChild(s);
    slider2.addEventListener('input', function () { setCursor(parseFloat(slider2.value), 'slider'); });
    playBtn2.addEventListener('click', function () { togglePlay(); });
    cursorHooks.push(function (t, from) { if (from !== 'slider') slider2.value = String(t); });
    playButtons.push(playBtn2);

    var W = Math.max(200, view.clientWidth || 418), H = Math.round(W * 9 / 16);  // the video's frame
    var renderer;
    try {
      renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    } catch (e) {
      view.appendChild(el('p', { cls: 'hint', text: 'No WebGL in this browser: ' + e.message }));
      s.setAttribute('data-webgl', '0');
      return;
    }
    s.setAttribute('data-webgl', '1');
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(W, H);
    view.appendChild(renderer.domElement);
    var scene = new THREE.Scene();
    scene.background = new THREE.Color(0xe9edf1);
    var camera = new THREE.PerspectiveCamera(sc.camera.fovy, W / H, 0.01, 60);
    camera.up.set(0, 0, 1);
    scene.add(new THREE.HemisphereLight(0xffffff, 0x8a96a3, 0.75));
    var key = new THREE.DirectionalLight(0xffffff, 0.55);
    key.position.set(0.4, 0.3, 1);
    camera.add(key);
    scene.add(camera);
    // The bodies: a group each, their geoms inside at the geom's pose in the body.
    var groups = sc.bodies.map(function (b) {
      var grp = new THREE.Group();
      grp.position.set(b.pose[0], b.pose[1], b.pose[2]);
      grp.quaternion.set(b.pose[4], b.pose[5], b.pose[6], b.pose[3]);
      scene.add(grp);
      return grp;
    });
    var meshes = 0;
    // One material per colour; buffer geometries (r111's plain ones convert at first draw).
    var materials = {};
    function material(rgba) {
      var key = rgba.join(',');
      if (!materials[key]) {
        materials[key] = new THREE.MeshPhongMaterial({ color: new THREE.Color(rgba[0], rgba[1], rgba[2]),
          shininess: 25, transparent: rgba[3] < 1, opacity: rgba[3] });
      }
      return materials[key];
    }
    function alongZ(geo) { geo.rotateX(Math.PI / 2); return geo; }  // three's cylinders run along Y
    var unitSphere = new THREE.SphereBufferGeometry(1, 32, 20);
    sc.geoms.forEach(function (g) {
      var m = material(g.rgba), obj, sz = g.size;
      if (g.type === 'plane') {
        var sx = sz[0] > 0 ? sz[0] : 5, sy = sz[1] > 0 ? sz[1] : 5;
        obj = new THREE.Group();
        obj.add(new THREE.Mesh(new THREE.PlaneBufferGeometry(2 * sx, 2 * sy), new THREE.MeshLambertMaterial({ color: m.color })));
        var grid = new THREE.GridHelper(2 * Math.max(sx, sy), Math.round(8 * Math.max(sx, sy)), 0x9aa4ae, 0xb7c0c8);
        grid.rotateX(Math.PI / 2);
        grid.position.z = 0.001;
        obj.add(grid);
      } else if (g.type === 'sphere') {
        obj = new THREE.Mesh(unitSphere, m);
        obj.scale.set(sz[0], sz[0], sz[0]);
      } else if (g.type === 'ellipsoid') {
        obj = new THREE.Mesh(unitSphere, m);
        obj.scale.set(sz[0], sz[1], sz[2]);
      } else if (g.type === 'cylinder') {
        obj = new THREE.Mesh(alongZ(new THREE.CylinderBufferGeometry(sz[0], sz[0], 2 * sz[1], 28)), m);
      } else if (g.type === 'capsule') {
        obj = new THREE.Group();
        obj.add(new THREE.Mesh(alongZ(new THREE.CylinderBufferGeometry(sz[0], sz[0], 2 * sz[1], 24, 1, true)), m));
        [-1, 1].forEach(function (k) {
          var cap = new THREE.Mesh(unitSphere, m);
          cap.scale.set(sz[0], sz[0], sz[0]);
          cap.position.z = k * sz[1];
          obj.add(cap);
        });
      } else if (g.type === 'box') {
        obj = new THREE.Mesh(new THREE.BoxBufferGeometry(2 * sz[0], 2 * sz[1], 2 * sz[2]), m);
      } else {
        return;
      }
      obj.position.set(g.pos[0], g.pos[1], g.pos[2]);
      obj.quaternion.set(g.quat[1], g.quat[2], g.quat[3], g.quat[0]);
      groups[g.body].add(obj);
      ++meshes;
    });
    s.setAttribute('data-geoms', String(meshes));
    // The frames: delta-coded integers, summed once here.
    var nm = sc.moving.length, stride = 7 * nm;
    function undelta(a, st) { var o = new Float32Array(a.length); for (var i = 0; i < a.length; ++i) o[i] = i < st ? a[i] : o[i - st] + a[i]; return o; }
    var poses = undelta(fr.poses, stride), tips = undelta(fr.tip, 3), fcs = undelta(fr.fc, 3);
    var arrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 0.05, 0xd62728, 0.015, 0.01);
    arrow.visible = false;
    [arrow.line, arrow.cone].forEach(function (o) { o.material.depthTest = false; o.renderOrder = 10; });
    scene.add(arrow);  // drawn over the probe, which it runs along
    var kPerN = 0.005;  // arrow length per newton [m/N]
    function showFrame(k) {
      k = clamp(k, 0, fr.count - 1);
      for (var j = 0; j < nm; ++j) {
        var b = k * stride + 7 * j, grp = groups[sc.moving[j]];
        grp.position.set(poses[b] / fr.pos_scale, poses[b + 1] / fr.pos_scale, poses[b + 2] / fr.pos_scale);
        grp.quaternion.set(poses[b + 4], poses[b + 5], poses[b + 6], poses[b + 3]).normalize();
      }
      var f = new THREE.Vector3(fcs[3 * k], fcs[3 * k + 1], fcs[3 * k + 2]).divideScalar(fr.force_scale);
      var n = f.length();
      arrow.visible = n > 0.2;
      if (arrow.visible) {
        arrow.position.set(tips[3 * k] / fr.pos_scale, tips[3 * k + 1] / fr.pos_scale, tips[3 * k + 2] / fr.pos_scale);
        arrow.setDirection(f.clone().normalize());
        arrow.setLength(Math.max(0.02, n * kPerN), 0.012, 0.008);
      }
      S.lastFrame = k;
      s.setAttribute('data-frame', String(k));
    }
    // Orbit about a target, Z up.
    var target = new THREE.Vector3().fromArray(sc.camera.target);
    var sph = { r: 1, th: 0, ph: 1 };
    function fromCamera(pos) {
      var o = new THREE.Vector3().fromArray(pos).sub(target);
      sph.r = o.length(); sph.th = Math.atan2(o.y, o.x); sph.ph = Math.acos(clamp(o.z / sph.r, -1, 1));
    }
    function place() {
      camera.position.set(target.x + sph.r * Math.sin(sph.ph) * Math.cos(sph.th),
                          target.y + sph.r * Math.sin(sph.ph) * Math.sin(sph.th),
                          target.z + sph.r * Math.cos(sph.ph));
      camera.lookAt(target);
      draw();
    }
    function resetView() { target.fromArray(sc.camera.target); fromCamera(sc.camera.pos); place(); }
    var drag = null;
    var cv = renderer.domElement;
    cv.addEventListener('contextmenu', function (e) { e.preventDefault(); });
    cv.addEventListener('pointerdown', function (e) { drag = { x: e.clientX, y: e.clientY, pan: e.button !== 0 || e.shiftKey }; cv.setPointerCapture(e.pointerId); });
    cv.addEventListener('pointerup', function () { drag = null; });
    cv.addEventListener('pointermove', function (e) {
      if (!drag) return;
      var dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      drag.x = e.clientX; drag.y = e.clientY;
      if (drag.pan) {
        var right = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 0);
        var up = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 1);
        var k = sph.r * 0.0018;
        target.addScaledVector(right, -dx * k).addScaledVector(up, dy * k);
      } else {
        sph.th -= dx * 0.008;
        sph.ph = clamp(sph.ph - dy * 0.008, 0.05, Math.PI - 0.05);
      }
      place();
    });
    cv.addEventListener('wheel', function (e) { e.preventDefault(); sph.r = clamp(sph.r * Math.exp(e.deltaY * 0.001), 0.05, 30); place(); }, { passive: false });
    cv.addEventListener('dblclick', resetView);
    resetBtn.addEventListener('click', resetView);
    var pending = false;
    function draw() {
      if (pending) return;
      pending = true;
      requestAnimationFrame(function () { pending = false; renderer.render(scene, camera); });
    }
    replay = { show: function (t) { showFrame(Math.round(t * fr.fps)); draw(); }, renderNow: function () { renderer.render(scene, camera); } };
    cursorHooks.push(function (t) { replay.show(t); });
    resetView();
    showFrame(0);
    renderer.render(scene, camera);
  })();

  // ---- 7. the video ----
  var video = null;
  if (D.video) {
    var vs = section('video', 'Video', D.video.src);
    vs.setAttribute('data-src', D.video.src);
    video = el('video', { controls: true, muted: true, preload: 'auto', src: D.video.src });
    video.setAttribute('playsinline', '');
    vs.appendChild(video);
    var vnote = el('div', { cls: 'hint', text: 'frame n shows t = n / fps: its time is the cursor' });
    vs.appendChild(vnote);
    side.appendChild(vs);
    video.addEventListener('loadedmetadata', function () {
      vs.setAttribute('data-duration', String(video.duration));
      if (!S.playing) video.currentTime = S.t;
    });
    video.addEventListener('error', function () {
      vs.setAttribute('data-error', '1');
      vnote.textContent = 'The video cannot be played here: ' + D.video.src + ' missing, or no H.264 in this browser.';
    });
    // The video's own controls move the cursor too.
    video.addEventListener('seeked', function () { if (!S.playing && Math.abs(video.currentTime - S.t) > 0.02) setCursor(video.currentTime, 'video'); });
    video.addEventListener('play', function () { if (!S.playing) startPlay(true); });
    video.addEventListener('pause', function () { if (S.playing && S.videoClock) stopPlay(); });
    cursorHooks.push(function (t, from) {
      if (from === 'video' || S.playing || video.readyState < 1) return;
      if (Math.abs(video.currentTime - t) > 0.01) video.currentTime = t;
    });
  }

  // ---- readout of the values at the cursor ----
  (function () {
    var s = section('readout', 'At the cursor');
    var t = el('table', { id: 'readout' });
    s.appendChild(t);
    side.appendChild(s);
    cursorHooks.push(function (tt) {
      t.textContent = '';
      t.appendChild(el('tr', null, [el('td', { text: 't' }), el('td', { cls: 'num', text: tText(tt) })]));
      readouts.forEach(function (r) { var v = r(tt); t.appendChild(el('tr', null, [el('td', { text: v[0] }), el('td', { cls: 'num', text: v[1] })])); });
    });
  })();

  // ---- playback ----
  var last = 0;
  function startPlay(fromVideo) {
    if (S.t >= DUR - 1e-6) setCursor(0, 'play');
    S.playing = true;
    S.videoClock = false;
    playButtons.forEach(function (b) { b.textContent = b === playBtn ? '❚❚ pause' : '❚❚'; });
    if (video && video.readyState >= 1 && !video.error) {
      if (!fromVideo) { video.currentTime = S.t; video.playbackRate = S.speed; video.play().catch(function () {}); }
      S.videoClock = true;
    }
    last = performance.now();
    requestAnimationFrame(tick);
  }
  function stopPlay() {
    S.playing = false;
    playButtons.forEach(function (b) { b.textContent = b === playBtn ? '▶ play' : '▶'; });
    if (video && !video.paused) video.pause();
  }
  function togglePlay() { if (S.playing) stopPlay(); else startPlay(false); }
  function tick(now) {
    if (!S.playing) return;
    var t;
    if (S.videoClock && video && !video.paused && video.currentTime < video.duration - 0.02) t = video.currentTime;
    else t = S.t + (now - last) / 1000 * S.speed;
    last = now;
    if (t >= DUR) { setCursor(DUR, 'play'); stopPlay(); return; }
    setCursor(t, 'play');
    requestAnimationFrame(tick);
  }
  playBtn.addEventListener('click', togglePlay);
  document.addEventListener('keydown', function (e) {
    if (e.target && (e.target.tagName === 'INPUT' || e.target.tagName === 'SELECT') && e.key !== ' ') return;
    if (e.key === ' ') { e.preventDefault(); togglePlay(); }
    else if (e.key === 'ArrowRight') setCursor(S.t + (e.shiftKey ? 1 : 1 / 30), 'key');
    else if (e.key === 'ArrowLeft') setCursor(S.t - (e.shiftKey ? 1 : 1 / 30), 'key');
  });
  window.addEventListener('resize', function () {
    measure();
    graphs.forEach(function (x) {
      x.box.style.width = x.widthOf() + 'px';
      x.g.resize(x.widthOf(), x.g.height_);
      placeCursor(x);
    });
  });

  // ---- start: a failed run opens at its first failure ----
  var foot = document.getElementById('foot');
  foot.appendChild(document.createTextNode('Written by ' + meta.generator + ' from ' + meta.rows +
    ' rows of log.csv. Plots: M4 down-sampling (each of ' + meta.buckets + ' time buckets, ' +
    Math.max(1, Math.floor(meta.buckets / 2)) + ' for the joints, keeps its first, last, minimum and ' +
    'maximum sample: peaks are exact). ' +
    'dygraphs and three.js inlined from Debian\'s libjs-dygraphs and libjs-three. '));
  var first = D.sortedExpectations.filter(function (e) { return !e.passed; })[0];
  if (first) select(first, first.row, true);
  else setCursor(meta.open_at || 0, 'start');
  // report.html#t=23.4 opens at that time (a link to "what happened at 23.4 s").
  var hash = /(?:^#|&)t=([0-9.]+)/.exec(location.hash);
  if (hash) setCursor(parseFloat(hash[1]), 'start');
  document.body.setAttribute('data-panels', Array.prototype.map.call(document.querySelectorAll('section.panel'), function (p) { return p.getAttribute('data-panel'); }).join('|'));
  if (replay) replay.renderNow();
  var errs = window.remediErrors.length;
  document.body.setAttribute('data-js-errors', String(errs));
  if (errs) foot.appendChild(el('span', { cls: 'err', text: errs + ' script error(s): ' + window.remediErrors.join('; ') }));
  document.body.setAttribute('data-init-ms', String(Math.round(performance.now() - T_START)));
  document.body.setAttribute('data-ready', '1');
})();
