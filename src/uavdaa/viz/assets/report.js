(function () {
'use strict';
var SVGNS = 'http' + '://www.w3.org/2000/svg';
var D = JSON.parse(document.getElementById('uavdaa-data').textContent);
var COLS = D.columns, NC = COLS.length, CI = {};
COLS.forEach(function (c, i) { CI[c.name] = i; });
var ROWS = D.rows, NRES = D.n_results;
var PAGE = 500;
var COLORS = ['#1f5fa8', '#e6730f', '#2e8b3a', '#c62828', '#7b4fb3', '#8c564b', '#d6479b', '#6f7780', '#a7a41f', '#13a3b8'];
var st = { sort: null, dir: 1, campaign: '', method: '', status: '', showRef: false, clauses: [], limit: PAGE,
           visible: new Set(D.visible), current: null };

function $(id) { return document.getElementById(id); }
function el(tag, attrs, text) {
  var e = document.createElement(tag);
  if (attrs) for (var k in attrs) e.setAttribute(k, attrs[k]);
  if (text !== undefined && text !== null) e.textContent = text;
  return e;
}
function sv(tag, attrs, parent) {
  var e = document.createElementNS(SVGNS, tag);
  if (attrs) for (var k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}
function fmt(v, type) {
  if (v === null || v === undefined) return '\u2013';
  if (type === 'bool') return v ? 'yes' : 'no';
  if (type === 'float') {
    if (typeof v !== 'number' || !isFinite(v)) return String(v);
    var a = Math.abs(v);
    if (a === 0) return '0';
    if (Number.isInteger(v) && a < 1e7) return String(v);
    if (a >= 1000) return v.toFixed(0);
    if (a >= 1) return v.toFixed(2);
    return v.toPrecision(3);
  }
  return String(v);
}
function deg(r) { return r === null || r === undefined ? '\u2013' : (r * 180 / Math.PI).toFixed(1) + '\u00B0'; }
function rowKey(r) { return r[CI.campaign] + '/' + r[CI.method] + '/' + r[CI.run]; }

// ------------------------------------------------------------------ filters
function parseValue(s) {
  s = s.trim();
  if ((s[0] === '"' && s.slice(-1) === '"') || (s[0] === "'" && s.slice(-1) === "'")) return s.slice(1, -1);
  var l = s.toLowerCase();
  if (l === 'true' || l === 'yes') return true;
  if (l === 'false' || l === 'no') return false;
  if (l === 'null' || l === 'none' || l === 'nan') return null;
  if (s !== '' && !isNaN(Number(s))) return Number(s);
  return s;
}
function parseExpr(text) {
  var out = [];
  text = text.trim();
  if (!text) return out;
  var parts = text.split(/\s+and\s+|&&|,|;/i);
  for (var i = 0; i < parts.length; i++) {
    var p = parts[i].trim();
    if (!p) continue;
    var m = /^([A-Za-z_][A-Za-z0-9_]*)\s*(<=|>=|==|!=|=|<|>)\s*(.*)$/.exec(p);
    if (!m) throw new Error('cannot read "' + p + '": write column operator value, e.g. min_separation_m < 50');
    if (!(m[1] in CI)) throw new Error('no column "' + m[1] + '"');
    if (m[3].trim() === '') throw new Error('"' + p + '": a value is missing');
    out.push({ col: CI[m[1]], op: m[2] === '=' ? '==' : m[2], val: parseValue(m[3]) });
  }
  return out;
}
function test(v, op, w) {
  if (w === null) return op === '==' ? v === null : op === '!=' ? v !== null : false;
  if (v === null || v === undefined) return op === '!=';
  if (typeof v === 'boolean' && typeof w === 'number') w = !!w;
  if (typeof v === 'number' && typeof w === 'string') return false;
  switch (op) {
    case '<': return v < w; case '<=': return v <= w; case '>': return v > w; case '>=': return v >= w;
    case '==': return v === w; case '!=': return v !== w;
  }
  return false;
}
function passes(i) {
  var r = ROWS[i];
  if (!st.showRef && i >= NRES) return false;
  if (st.campaign && r[CI.campaign] !== st.campaign) return false;
  if (st.method && r[CI.method] !== st.method) return false;
  if (st.status && r[CI.status] !== st.status) return false;
  for (var k = 0; k < st.clauses.length; k++) {
    var c = st.clauses[k];
    if (!test(r[c.col], c.op, c.val)) return false;
  }
  return true;
}
function selected() {
  var idx = [];
  for (var i = 0; i < ROWS.length; i++) if (passes(i)) idx.push(i);
  if (st.sort !== null) {
    var c = st.sort, d = st.dir;
    idx.sort(function (a, b) {
      var x = ROWS[a][c], y = ROWS[b][c];
      var xn = x === null || x === undefined, yn = y === null || y === undefined;
      if (xn || yn) return xn && yn ? a - b : xn ? 1 : -1;  // missing values last, either way
      if (x < y) return -d; if (x > y) return d; return a - b;
    });
  }
  return idx;
}

// ------------------------------------------------------------------ the runs table
function visibleCols() { return COLS.map(function (c, i) { return i; }).filter(function (i) { return st.visible.has(COLS[i].name); }); }
function renderHead() {
  var tr = $('runs-head'); tr.textContent = '';
  tr.appendChild(el('th', { 'class': 'txt', 'title': 'open the run: its replay, or how to reproduce it' }, 'view'));
  visibleCols().forEach(function (i) {
    var c = COLS[i];
    var th = el('th', { 'data-col': c.name, 'title': (c.about || c.name) + ' (click to sort)' }, c.name);
    if (st.sort === i) th.className = st.dir > 0 ? 'sorted-asc' : 'sorted-desc';
    th.addEventListener('click', function () {
      if (st.sort === i) st.dir = -st.dir; else { st.sort = i; st.dir = 1; }
      renderHead(); renderBody();
    });
    tr.appendChild(th);
  });
}
function renderBody() {
  var idx = selected();
  var tb = $('runs-body'); tb.textContent = '';
  var vc = visibleCols();
  var n = Math.min(idx.length, st.limit);
  var frag = document.createDocumentFragment();
  for (var k = 0; k < n; k++) {
    var i = idx[k], r = ROWS[i];
    var tr = el('tr', { 'data-row': String(i) });
    if (i >= NRES) tr.className = 'ref';
    if (st.current === i) tr.className += ' current';
    var td = el('td', { 'class': 'txt' });
    var has = rowKey(r) in D.replays;
    var b = el('button', { 'class': 'view ' + (has ? 'has' : 'none'), 'data-row': String(i),
                           'title': has ? 'play the stored replay' : 'no replay stored: details and command line' },
               has ? '\u25B6 replay' : 'details');
    b.addEventListener('click', onView);
    td.appendChild(b); tr.appendChild(td);
    for (var j = 0; j < vc.length; j++) {
      var c = COLS[vc[j]], v = r[vc[j]];
      var cell = el('td', { 'data-col': c.name }, fmt(v, c.type));
      var cls = 'c-' + c.name + (c.type === 'string' ? ' txt' : '');
      if ((c.name === 'status' && v !== 'ok') || ((c.name === 'loss_of_separation' || c.name === 'nmac') && v === true)) cls += ' bad';
      cell.className = cls;
      if (c.type === 'float' && v !== null) cell.title = String(v);
      tr.appendChild(cell);
    }
    frag.appendChild(tr);
  }
  tb.appendChild(frag);
  $('runs-count').textContent = idx.length + ' of ' + (st.showRef ? ROWS.length : NRES) + ' runs' +
      (idx.length > n ? ' (first ' + n + ' shown)' : '');
  $('runs-more').hidden = idx.length <= n;
}
function onView(ev) { openRun(Number(ev.currentTarget.getAttribute('data-row'))); }

function fillSelect(id, values) {
  var s = $(id);
  values.forEach(function (v) { s.appendChild(el('option', { value: v }, v)); });
}
function distinct(col, all) {
  var seen = new Set(), out = [];
  var n = all ? ROWS.length : NRES;
  for (var i = 0; i < n; i++) { var v = ROWS[i][col]; if (v !== null && !seen.has(v)) { seen.add(v); out.push(v); } }
  return out;
}
function setupTable() {
  fillSelect('f-campaign', distinct(CI.campaign, true));
  fillSelect('f-method', distinct(CI.method, true));
  fillSelect('f-status', distinct(CI.status, true));
  $('f-campaign').addEventListener('change', function (e) { st.campaign = e.target.value; st.limit = PAGE; renderBody(); });
  $('f-method').addEventListener('change', function (e) { st.method = e.target.value; st.limit = PAGE; renderBody(); });
  $('f-status').addEventListener('change', function (e) { st.status = e.target.value; st.limit = PAGE; renderBody(); });
  $('f-ref').addEventListener('change', function (e) { st.showRef = e.target.checked; renderBody(); });
  $('f-ref').disabled = ROWS.length === NRES;
  var onExpr = function () {
    var box = $('f-expr');
    try { st.clauses = parseExpr(box.value); box.classList.remove('bad'); $('f-expr-msg').textContent = ''; }
    catch (err) { box.classList.add('bad'); $('f-expr-msg').textContent = err.message; return; }
    st.limit = PAGE; renderBody();
  };
  $('f-expr').addEventListener('input', onExpr);
  $('f-clear').addEventListener('click', function () {
    $('f-expr').value = ''; $('f-campaign').value = ''; $('f-method').value = ''; $('f-status').value = '';
    st.campaign = st.method = st.status = ''; st.sort = null; st.dir = 1; onExpr(); renderHead();
  });
  $('runs-more').addEventListener('click', function () { st.limit += PAGE * 4; renderBody(); });
  var grid = $('col-grid');
  COLS.forEach(function (c) {
    var lab = el('label', { title: c.about || '' });
    var cb = el('input', { type: 'checkbox', 'data-col': c.name });
    cb.checked = st.visible.has(c.name);
    cb.addEventListener('change', function () {
      if (cb.checked) st.visible.add(c.name); else st.visible.delete(c.name);
      renderHead(); renderBody();
    });
    lab.appendChild(cb); lab.appendChild(document.createTextNode(' ' + c.name + ' (' + c.type + ')'));
    grid.appendChild(lab);
  });
  var dl = $('col-list');
  COLS.forEach(function (c) { dl.appendChild(el('option', { value: c.name })); });
  renderHead(); renderBody();
}

// ------------------------------------------------------------------ replays
var cache = {};
function b64bytes(b64) {
  var bin = atob(b64.replace(/\s+/g, ''));
  var u = new Uint8Array(bin.length);
  for (var i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
  return u;
}
function loadReplay(key) {
  if (cache[key]) return cache[key];
  if (typeof DecompressionStream === 'undefined')
    return Promise.reject(new Error('this browser has no DecompressionStream (use Chromium 80+, Firefox 113+ or Safari 16.4+)'));
  var node = $(D.replays[key]);
  var stream = new Blob([b64bytes(node.textContent)]).stream().pipeThrough(new DecompressionStream('gzip'));
  cache[key] = new Response(stream).text().then(JSON.parse);
  cache[key].catch(function () { delete cache[key]; });
  return cache[key];
}
var player = null;
function openRun(i, atTime) {
  var r = ROWS[i];
  st.current = i;
  Array.prototype.forEach.call(document.querySelectorAll('#runs-body tr.current'), function (t) { t.classList.remove('current'); });
  var tr = document.querySelector('#runs-body tr[data-row="' + i + '"]');
  if (tr) tr.classList.add('current');
  var v = $('viewer'); v.hidden = false;
  $('viewer-link').setAttribute('href', '#replay=' + encodeURIComponent(rowKey(r)));
  $('viewer-title').textContent = r[CI.campaign] + ' \u00B7 ' + r[CI.method] + ' \u00B7 run ' + r[CI.run] +
      ' \u00B7 seed ' + r[CI.seed] + (r[CI.scenario] ? ' \u00B7 ' + r[CI.scenario] : '') + (i >= NRES ? ' (unequipped reference run)' : '');
  var mt = $('viewer-metrics'); mt.textContent = '';
  COLS.forEach(function (c, j) {
    var t = el('tr'); t.appendChild(el('th', { 'class': 'txt' }, c.name));
    t.appendChild(el('td', { 'class': c.type === 'string' ? 'txt' : '' }, fmt(r[j], c.type))); mt.appendChild(t);
  });
  var msg = $('viewer-msg'); msg.textContent = ''; msg.className = '';
  stop();
  var key = rowKey(r);
  if (!(key in D.replays)) {
    $('player').hidden = true;
    msg.className = 'warn';
    var why = D.unembedded[key] ? 'the replay ' + D.unembedded[key] + ' is stored but was not embedded (report size limit)' : 'no replay stored';
    msg.appendChild(el('b', null, why.charAt(0).toUpperCase() + why.slice(1) + ' for this run.'));
    var cmd = D.commands[String(i)];
    if (cmd) {
      msg.appendChild(el('div', null, 'This command line flies it again (same scenario, method and seed; ' +
          'it assumes the campaign set no other override or sensor filter, which the results row does not record):'));
      msg.appendChild(el('code', { id: 'viewer-cmd' }, cmd));
    } else {
      msg.appendChild(el('div', null, 'It is not a single built-in scenario, so no `uavdaa run` command line rebuilds it; ' +
          'rerun its campaign (same name, seed and arguments) with replays kept.'));
    }
    v.scrollIntoView({ block: 'start' });
    return;
  }
  $('player').hidden = true;
  msg.textContent = 'decompressing the replay\u2026';
  loadReplay(key).then(function (data) {
    if (st.current !== i) return;
    msg.textContent = '';
    $('player').hidden = false;
    player = buildPlayer(data);
    if (atTime !== undefined && atTime !== null) player.seek(atTime);
    v.scrollIntoView({ block: 'start' });
  }, function (err) {
    msg.className = 'warn';
    msg.textContent = 'The replay could not be read: ' + err.message;
  });
}

// ------------------------------------------------------------------ the player
var timer = null;
function stop() {
  if (timer !== null) { cancelAnimationFrame(timer); timer = null; }
  var b = $('replay-play'); if (b) b.textContent = '\u25B6 play';
}
function finite(p) { return p && p[0] !== null && p[1] !== null; }
function buildPlayer(R) {
  var svg = $('replay-svg'); svg.textContent = '';
  var F = R.frames, nV = R.vehicles.length;
  var xs = [], ys = [];
  function add(p) { if (finite(p)) { xs.push(p[0]); ys.push(p[1]); } }
  R.obstacles.forEach(function (o) { o.vertices.forEach(add); });
  R.vehicles.forEach(function (v) { add(v.start); add(v.goal); });
  F.forEach(function (f) { f.pos.forEach(add); });
  var x0 = Math.min.apply(null, xs), x1 = Math.max.apply(null, xs), y0 = Math.min.apply(null, ys), y1 = Math.max.apply(null, ys);
  var m = 0.06 * Math.max(x1 - x0, y1 - y0, 100);
  x0 -= m; x1 += m; y0 -= m; y1 += m;
  var W = 760, s = W / (x1 - x0), H = Math.max(260, Math.min(700, (y1 - y0) * s));
  s = Math.min(s, H / (y1 - y0));
  var ox = (W - (x1 - x0) * s) / 2, oy = (H - (y1 - y0) * s) / 2;
  function X(x) { return ox + (x - x0) * s; }
  function Y(y) { return oy + (y1 - y) * s; }
  svg.setAttribute('viewBox', '0 0 ' + W + ' ' + H.toFixed(0));
  // a 100/200/500 m grid for scale
  var span = Math.max(x1 - x0, y1 - y0), step = span > 3000 ? 500 : span > 1200 ? 200 : 100;
  var grid = sv('g', { stroke: '#e8ecf0', 'stroke-width': 1 }, svg);
  for (var gx = Math.ceil(x0 / step) * step; gx <= x1; gx += step) sv('line', { x1: X(gx), x2: X(gx), y1: 0, y2: H }, grid);
  for (var gy = Math.ceil(y0 / step) * step; gy <= y1; gy += step) sv('line', { x1: 0, x2: W, y1: Y(gy), y2: Y(gy) }, grid);
  var sb = sv('g', {}, svg);
  sv('line', { x1: 12, x2: 12 + step * s, y1: H - 12, y2: H - 12, stroke: '#333', 'stroke-width': 2 }, sb);
  sv('text', { x: 12, y: H - 17, 'font-size': 11, fill: '#333' }, sb).textContent = step + ' m';
  var obs = {};
  R.obstacles.forEach(function (o) {
    var pts = o.vertices.map(function (p) { return X(p[0]).toFixed(1) + ',' + Y(p[1]).toFixed(1); }).join(' ');
    obs[o.name] = sv('polygon', { points: pts, 'class': 'obstacle', 'data-name': o.name }, svg);
    var cx = 0, cy = 0; o.vertices.forEach(function (p) { cx += p[0]; cy += p[1]; });
    var t = sv('text', { x: X(cx / o.vertices.length), y: Y(cy / o.vertices.length), 'font-size': 10, fill: '#333',
                         'text-anchor': 'middle', 'dominant-baseline': 'middle' }, svg);
    t.textContent = o.name;
  });
  // full paths (faint), travelled parts (solid), starts and goals
  var gPath = sv('g', { fill: 'none' }, svg), trav = [];
  var own = R.vehicles[0];
  sv('line', { x1: X(own.start[0]), y1: Y(own.start[1]), x2: X(own.goal[0]), y2: Y(own.goal[1]), stroke: '#333',
               'stroke-dasharray': '5 4', 'stroke-width': 0.8 }, gPath);
  for (var i = 0; i < nV; i++) {
    var col = COLORS[i % COLORS.length];
    var pts = [];
    F.forEach(function (f) { var p = f.pos[i]; if (finite(p)) pts.push(X(p[0]).toFixed(1) + ',' + Y(p[1]).toFixed(1)); });
    sv('polyline', { points: pts.join(' '), stroke: col, 'stroke-width': 1, opacity: 0.35 }, gPath);
    trav.push(sv('polyline', { points: '', stroke: col, 'stroke-width': i === 0 ? 2.4 : 1.6 }, gPath));
    var v = R.vehicles[i];
    sv('circle', { cx: X(v.start[0]), cy: Y(v.start[1]), r: 3, fill: '#222' }, gPath);
    var gx2 = X(v.goal[0]), gy2 = Y(v.goal[1]);
    sv('path', { d: 'M' + (gx2 - 4) + ',' + (gy2 - 4) + 'L' + (gx2 + 4) + ',' + (gy2 + 4) + 'M' + (gx2 - 4) + ',' + (gy2 + 4) +
                 'L' + (gx2 + 4) + ',' + (gy2 - 4), stroke: '#222', 'stroke-width': 1.5 }, gPath);
  }
  // the ownship's estimates of the others: 2-sigma circle (dashed), the estimate (cross), Rp (solid orange)
  var gEst = sv('g', { id: 'estimates' }, svg), est = [];
  for (var j = 1; j < nV; j++) {
    var g = sv('g', { 'data-id': R.vehicles[j].id }, gEst);
    est.push({
      g: g,
      sig: sv('circle', { 'class': 'est-ring', r: 0, fill: 'rgba(120,120,120,0.08)', stroke: '#666', 'stroke-dasharray': '4 3', 'stroke-width': 1 }, g),
      rp: sv('circle', { 'class': 'rp-ring', r: 0, fill: 'none', stroke: '#e6730f', 'stroke-width': 1.6 }, g),
      x: sv('path', { d: '', stroke: '#444', 'stroke-width': 1.6, fill: 'none' }, g),
      id: R.vehicles[j].id
    });
  }
  var gArc = sv('g', { id: 'arcs' }, svg);
  var r0 = sv('circle', { id: 'r0-ring', r: R.R0 * s, fill: 'none', stroke: '#1f5fa8', 'stroke-dasharray': '2 3', 'stroke-width': 1 }, svg);
  var gRay = sv('g', { id: 'rays' }, svg);
  var markers = [], hdgs = [], labels = [];
  for (var k = nV - 1; k >= 0; k--) {
    var c2 = COLORS[k % COLORS.length];
    hdgs[k] = sv('line', { stroke: c2, 'stroke-width': 2 }, svg);
    markers[k] = sv('circle', { r: k === 0 ? 6.5 : 5, fill: c2, stroke: '#fff', 'stroke-width': 1.5,
                               id: k === 0 ? 'own-marker' : 'vehicle-marker-' + k, 'class': 'vehicle-marker' }, svg);
    labels[k] = sv('text', { 'font-size': 11, fill: c2, 'font-weight': 600 }, svg);
    labels[k].textContent = R.vehicles[k].id;
  }
  var side = buildSideView(R);
  var slider = $('replay-slider');
  slider.min = 0; slider.max = F.length - 1; slider.step = 1; slider.value = 0;
  var WEDGE = 70, RAY = 120;
  function pt(cx, cy, a, r) { return [cx + r * Math.cos(a), cy - r * Math.sin(a)]; }
  function wedge(cx, cy, a, b, r) {
    var L = ((b - a) % (2 * Math.PI) + 2 * Math.PI) % (2 * Math.PI);
    if (L < 1e-9 && Math.abs(Math.abs(b - a) - 2 * Math.PI) < 1e-3) L = 2 * Math.PI;
    if (L >= 2 * Math.PI - 1e-6)
      return 'M' + (cx - r) + ',' + cy + 'a' + r + ',' + r + ' 0 1 0 ' + (2 * r) + ',0a' + r + ',' + r + ' 0 1 0 ' + (-2 * r) + ',0Z';
    var p = pt(cx, cy, a, r), q = pt(cx, cy, a + L, r);
    return 'M' + cx.toFixed(1) + ',' + cy.toFixed(1) + 'L' + p[0].toFixed(1) + ',' + p[1].toFixed(1) +
           'A' + r + ',' + r + ' 0 ' + (L > Math.PI ? 1 : 0) + ' 0 ' + q[0].toFixed(1) + ',' + q[1].toFixed(1) + 'Z';
  }
  function ray(cx, cy, a, len, attrs, label) {
    var q = pt(cx, cy, a, len);
    var l = sv('line', Object.assign({ x1: cx, y1: cy, x2: q[0], y2: q[1] }, attrs), gRay);
    if (label) {
      var e = pt(cx, cy, a, len + 10);
      var t = sv('text', { x: e[0], y: e[1], 'font-size': 11, fill: attrs.stroke, 'text-anchor': 'middle',
                           'dominant-baseline': 'middle', 'font-weight': 600 }, gRay);
      t.textContent = label;
    }
    return l;
  }
  // the DGC decision in force at frame k: this frame's, else the latest before it
  var lastDec = [];
  for (var f = 0, last = -1; f < F.length; f++) { if (F[f].dgc) last = f; lastDec.push(last); }
  var anyDgc = F.some(function (f) { return !!f.dgc; });
  function show(k) {
    var f = F[k];
    for (var i = 0; i < nV; i++) {
      var p = f.pos[i];
      var pts = [];
      for (var q = 0; q <= k; q++) { var pq = F[q].pos[i]; if (finite(pq)) pts.push(X(pq[0]).toFixed(1) + ',' + Y(pq[1]).toFixed(1)); }
      trav[i].setAttribute('points', pts.join(' '));
      var vis = finite(p);
      markers[i].style.display = hdgs[i].style.display = labels[i].style.display = vis ? '' : 'none';
      if (!vis) continue;
      var cx = X(p[0]), cy = Y(p[1]);
      markers[i].setAttribute('cx', cx.toFixed(2)); markers[i].setAttribute('cy', cy.toFixed(2));
      labels[i].setAttribute('x', (cx + 8).toFixed(1)); labels[i].setAttribute('y', (cy - 8).toFixed(1));
      if (side) labels[i].textContent = R.vehicles[i].id + (f.alt && f.alt[i] !== null ? ' ' + f.alt[i].toFixed(0) + ' m' : '');
      var h = f.hdg[i];
      if (h !== null) {
        var e = pt(cx, cy, h, 16);
        hdgs[i].setAttribute('x1', cx); hdgs[i].setAttribute('y1', cy); hdgs[i].setAttribute('x2', e[0]); hdgs[i].setAttribute('y2', e[1]);
      }
    }
    var op = f.pos[0], ocx = finite(op) ? X(op[0]) : null, ocy = finite(op) ? Y(op[1]) : null;
    r0.style.display = ocx === null ? 'none' : '';
    if (ocx !== null) { r0.setAttribute('cx', ocx); r0.setAttribute('cy', ocy); }
    var di = lastDec[k], d = di >= 0 ? F[di].dgc : null;
    est.forEach(function (E, jj) {
      var j = jj + 1, p = f.est[j], sg = f.sig[j];
      if (!finite(p)) { E.g.style.display = 'none'; return; }
      E.g.style.display = '';
      var cx = X(p[0]), cy = Y(p[1]);
      E.sig.setAttribute('cx', cx); E.sig.setAttribute('cy', cy); E.sig.setAttribute('r', sg === null ? 0 : 2 * sg * s);
      E.x.setAttribute('d', 'M' + (cx - 5) + ',' + (cy - 5) + 'L' + (cx + 5) + ',' + (cy + 5) + 'M' + (cx - 5) + ',' + (cy + 5) + 'L' + (cx + 5) + ',' + (cy - 5));
      var rp = d && d.Rp ? d.Rp[E.id] : undefined;
      E.rp.setAttribute('cx', cx); E.rp.setAttribute('cy', cy);
      E.rp.setAttribute('r', rp === undefined || rp === null ? 0 : rp * s);
      E.rp.style.display = rp === undefined || rp === null ? 'none' : '';
      var isDef = !!(d && d.by === E.id);
      E.sig.classList.toggle('defining', isDef); E.rp.classList.toggle('defining', isDef);
    });
    Object.keys(obs).forEach(function (n) { obs[n].classList.toggle('defining', !!(d && d.by === n)); });
    gArc.textContent = ''; gRay.textContent = '';
    if (d && ocx !== null) {
      d.arcs.forEach(function (a) { sv('path', { d: wedge(ocx, ocy, a[0], a[1], WEDGE), 'class': 'arc-wedge' }, gArc); });
      if (d.theta_way !== null) ray(ocx, ocy, d.theta_way, RAY * 0.8, { stroke: '#6f7780', 'stroke-width': 1.2, 'stroke-dasharray': '2 3', id: 'way-ray' }, '');
      if (d.target !== null && d.status !== 'clear') ray(ocx, ocy, d.target, RAY * 0.9, { stroke: '#2e8b3a', 'stroke-width': 1.6, 'stroke-dasharray': '6 3', id: 'target-ray' }, '');
      if (d.edge !== null) ray(ocx, ocy, d.edge, RAY, { stroke: '#c62828', 'stroke-width': 2.4, id: 'edge-ray' }, 'edge');
    }
    $('replay-time').textContent = 't = ' + f.t.toFixed(1) + ' s';
    describe(R, f, d, di >= 0 ? F[di].t : null, anyDgc);
    drawCursor(k);
  }
  function describe(R, f, d, td, anyDgc) {
    var box = $('decision'); box.textContent = '';
    if (!d) {
      box.appendChild(el('div', null, anyDgc ? 'No DGC decision yet.' :
          'No DGC decision records in this replay (the ownship flies ' + R.method + '; arcs, edges and Rp are DGC\u2019s).'));
      return;
    }
    var head = el('div');
    head.appendChild(el('span', { 'class': 'status ' + d.status, id: 'decision-status' }, d.status));
    head.appendChild(document.createTextNode(td !== null && Math.abs(td - f.t) > 1e-6 ? '  (decision at t = ' + td.toFixed(1) + ' s)' : ''));
    box.appendChild(head);
    var dl = el('dl', { 'class': 'kv' });
    function kv(k, v, id) { dl.appendChild(el('dt', null, k)); dl.appendChild(el('dd', id ? { id: id } : null, v)); }
    var byKind = d.by === null ? '' : (R.obstacles.some(function (o) { return o.name === d.by; }) ? ' (obstacle)' : ' (intruder)');
    kv('side', d.side === null ? '\u2013' : d.side, 'decision-side');
    kv('defining object', d.by === null ? '\u2013' : d.by + byKind, 'decision-by');
    kv('theorems', d.theorems.length ? d.theorems.map(function (t) { return 'Theorem ' + t; }).join(', ') : 'none', 'decision-theorems');
    kv('chosen edge', deg(d.edge));
    kv('target heading', deg(d.target));
    kv('waypoint bearing', deg(d.theta_way));
    kv('heading', deg(f.hdg[0]));
    kv('blocked arcs', d.arcs.length ? d.arcs.map(function (a) { return '[' + deg(a[0]) + ', ' + deg(a[1]) + ']'; }).join(' ') : 'none', 'decision-arcs');
    if (side) {
      kv('altitude', f.alt && f.alt[0] !== null ? f.alt[0].toFixed(1) + ' m' : '\u2013', 'decision-altitude');
      if (d.dimension !== undefined) kv('resolved in', d.dimension === null ? '\u2013' : d.dimension, 'decision-dimension');
      if (d.vz !== undefined) kv('vertical speed command', d.vz === null ? '\u2013' : d.vz.toFixed(2) + ' m/s', 'decision-vz');
      if (d.reason !== undefined) kv('why', d.reason, 'decision-reason');
    }
    var rps = Object.keys(d.Rp || {});
    kv('Rp', rps.length ? rps.map(function (n) { return n + ' ' + d.Rp[n].toFixed(1) + ' m'; }).join(', ') : 'no intruder recognised');
    box.appendChild(dl);
  }
  // distance to the nearest obstacle and vehicle against time, computed here from the frames
  var dsv = $('dist-svg'); dsv.textContent = '';
  function segDist(p, a, b) {
    var dx = b[0] - a[0], dy = b[1] - a[1], L = dx * dx + dy * dy;
    var t = L > 0 ? Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / L)) : 0;
    var ex = a[0] + t * dx - p[0], ey = a[1] + t * dy - p[1];
    return Math.sqrt(ex * ex + ey * ey);
  }
  function inside(p, V) {
    var c = false;
    for (var i = 0, j = V.length - 1; i < V.length; j = i++) {
      if ((V[i][1] > p[1]) !== (V[j][1] > p[1]) && p[0] < (V[j][0] - V[i][0]) * (p[1] - V[i][1]) / (V[j][1] - V[i][1]) + V[i][0]) c = !c;
    }
    return c;
  }
  var dObs = [], dVeh = [];
  F.forEach(function (f) {
    var p = f.pos[0];
    if (!finite(p)) { dObs.push(null); dVeh.push(null); return; }
    var best = Infinity;
    R.obstacles.forEach(function (o) {
      var V = o.vertices, m2 = Infinity;
      for (var i = 0; i < V.length; i++) m2 = Math.min(m2, segDist(p, V[i], V[(i + 1) % V.length]));
      best = Math.min(best, inside(p, V) ? -m2 : m2);
    });
    dObs.push(isFinite(best) ? best : null);
    var bv = Infinity;
    for (var j = 1; j < nV; j++) { var q = f.pos[j]; if (finite(q)) bv = Math.min(bv, Math.hypot(p[0] - q[0], p[1] - q[1])); }
    dVeh.push(isFinite(bv) ? bv : null);
  });
  var DW = 760, DH = 160, pl = 40, pr = 10, pt2 = 18, pb = 22;
  var tmax = F[F.length - 1].t || 1, ymax = Math.max(4 * R.R0, 1);
  var cur = null;
  (function () {
    dsv.setAttribute('viewBox', '0 0 ' + DW + ' ' + DH);
    function tx(t) { return pl + (DW - pl - pr) * t / tmax; }
    function ty(v) { return pt2 + (DH - pt2 - pb) * (1 - Math.max(Math.min(v, ymax), Math.min(0, ymax)) / ymax); }
    var ymin = 0;
    sv('rect', { x: pl, y: pt2, width: DW - pl - pr, height: DH - pt2 - pb, fill: 'none', stroke: '#bbb' }, dsv);
    sv('line', { x1: pl, x2: DW - pr, y1: ty(R.R0), y2: ty(R.R0), stroke: '#222', 'stroke-dasharray': '5 4' }, dsv);
    sv('text', { x: DW - pr - 4, y: ty(R.R0) - 3, 'font-size': 10, 'text-anchor': 'end' }, dsv).textContent = 'R0 = ' + R.R0 + ' m';
    [0, ymax / 2, ymax].forEach(function (v) { sv('text', { x: pl - 4, y: ty(v) + 3, 'font-size': 10, 'text-anchor': 'end' }, dsv).textContent = v.toFixed(0); });
    for (var t = 0; t <= tmax; t += tmax > 200 ? 50 : 20) sv('text', { x: tx(t), y: DH - 8, 'font-size': 10, 'text-anchor': 'middle' }, dsv).textContent = t + ' s';
    function line(vals, col, label) {
      var pts = [];
      vals.forEach(function (v, k) { if (v !== null) pts.push(tx(F[k].t).toFixed(1) + ',' + ty(v).toFixed(1)); });
      sv('polyline', { points: pts.join(' '), fill: 'none', stroke: col, 'stroke-width': 1.5 }, dsv);
    }
    if (R.obstacles.length) line(dObs, '#555c66');
    if (nV > 1) line(dVeh, '#e6730f');
    sv('text', { x: pl, y: 12, 'font-size': 10, fill: '#555c66' }, dsv).textContent = 'ownship distance (m, clipped at 4 R0): to the nearest obstacle (grey), to the nearest vehicle (orange)';
    cur = sv('line', { y1: pt2, y2: DH - pb, stroke: '#1f5fa8', 'stroke-width': 1.5, id: 'dist-cursor' }, dsv);
    cur._tx = tx;
  })();
  function drawCursor(k) {
    if (cur) { var x = cur._tx(F[k].t); cur.setAttribute('x1', x); cur.setAttribute('x2', x); }
    if (side) side.show(k);
  }
  var api = {
    frames: F.length, show: show,
    seek: function (t) {
      var k = 0;
      while (k < F.length - 1 && F[k].t < t - 1e-9) k++;
      slider.value = k; show(k);
    },
    step: function (dtReal) {
      var k = Number(slider.value);
      var speed = Number($('replay-speed').value);
      api._acc = (api._acc || 0) + dtReal * speed;
      var dtf = F.length > 1 ? (F[F.length - 1].t - F[0].t) / (F.length - 1) : 1;
      while (api._acc >= dtf && k < F.length - 1) { api._acc -= dtf; k++; }
      if (k !== Number(slider.value)) { slider.value = k; show(k); }
      return k < F.length - 1;
    }
  };
  show(0);
  return api;
}
// 3-D replays (h0 and altitudes): a side view under the plan view, altitude against distance along the
// ownship's route (start to goal), as uavdaa.viz.replay.side_view_geometry draws it; 2-D replays: none
function is3d(R) { return R.h0 !== undefined && R.h0 !== null && R.frames.some(function (f) { return !!f.alt; }); }
function buildSideView(R) {
  var old = $('side-svg'); if (old) old.parentNode.removeChild(old);
  if (!is3d(R)) return null;
  var F = R.frames, nV = R.vehicles.length, h0 = R.h0, ref = R.altitude_reference;
  var svg = document.createElementNS('http://www.w3.org/2000/svg', 'svg');
  svg.setAttribute('id', 'side-svg'); svg.setAttribute('role', 'img'); svg.setAttribute('aria-label', 'side view');
  var plan = $('replay-svg'); plan.parentNode.insertBefore(svg, plan.nextSibling);
  var a = R.vehicles[0].start, b = R.vehicles[0].goal, L = Math.hypot(b[0] - a[0], b[1] - a[1]);
  var ux = L > 1e-9 ? (b[0] - a[0]) / L : 1, uy = L > 1e-9 ? (b[1] - a[1]) / L : 0;
  function along(p) { return (p[0] - a[0]) * ux + (p[1] - a[1]) * uy; }
  function lateral(p) { return -(p[0] - a[0]) * uy + (p[1] - a[1]) * ux; }
  var S = [], latMax = 0, ss = [], zs = [];
  F.forEach(function (f) {
    var row = [];
    for (var i = 0; i < nV; i++) {
      var p = f.pos[i], z = f.alt ? f.alt[i] : null;
      if (!finite(p) || z === null || z === undefined) { row.push(null); continue; }
      var q = [along(p), z]; row.push(q); ss.push(q[0]); zs.push(z);
      if (i === 0) latMax = Math.max(latMax, Math.abs(lateral(p)));
    }
    S.push(row);
  });
  if (!ss.length) { ss = [0, 1]; zs = [0, 1]; }
  var s0 = Math.min.apply(null, ss), s1 = Math.max.apply(null, ss);
  var z0 = Math.min.apply(null, zs) - 2 * h0, z1 = Math.max.apply(null, zs) + 2 * h0;
  var corridor = latMax + R.R0, boxes = [];
  R.obstacles.forEach(function (o) {
    var V = o.vertices.filter(finite); if (!V.length) return;
    var lats = V.map(lateral);
    if (Math.min.apply(null, lats) > corridor || Math.max.apply(null, lats) < -corridor) return;
    var sv_ = V.map(along);
    var every = !!(ref && o.ref && String(o.ref).toUpperCase() !== String(ref).toUpperCase());
    var lo = every ? null : o.lower, hi = every ? null : o.upper;
    boxes.push({ a: Math.min.apply(null, sv_), b: Math.max.apply(null, sv_), lo: lo, hi: hi, every: every,
                 name: o.name + (every ? ' (' + o.ref + ': all altitudes)' : '') });
    [lo, hi].forEach(function (lim) {
      if (lim !== null && lim !== undefined && lim >= z0 - 4 * h0 && lim <= z1 + 4 * h0) { z0 = Math.min(z0, lim - 0.5 * h0); z1 = Math.max(z1, lim + 0.5 * h0); }
    });
  });
  var m = 0.04 * Math.max(s1 - s0, 100); s0 -= m; s1 += m;
  if (z1 - z0 < 1) { z0 -= 1; z1 += 1; }
  var W = 760, H = 220, pl = 52, pr = 10, pt = 16, pb = 30;
  svg.setAttribute('viewBox', '0 0 ' + W + ' ' + H);
  function X(v) { return pl + (v - s0) / (s1 - s0) * (W - pl - pr); }
  function Y(v) { return H - pb - (v - z0) / (z1 - z0) * (H - pt - pb); }
  function clipZ(v, dflt) { return v === null || v === undefined ? dflt : Math.min(Math.max(v, z0), z1); }
  sv('rect', { x: pl, y: pt, width: W - pl - pr, height: H - pt - pb, fill: 'none', stroke: '#bbb' }, svg);
  boxes.forEach(function (bx) {
    var ya = Y(clipZ(bx.hi, z1)), yb = Y(clipZ(bx.lo, z0));
    sv('rect', { x: X(bx.a), y: ya, width: Math.max(X(bx.b) - X(bx.a), 1), height: Math.max(yb - ya, 1),
                 'class': 'side-zone', 'data-name': bx.name, fill: bx.every ? 'rgba(120,120,120,0.25)' : '#c4c4c4',
                 'fill-opacity': 0.7, stroke: '#4d4d4d', 'stroke-dasharray': bx.every ? '3 2' : '' }, svg);
    sv('text', { x: (X(bx.a) + X(bx.b)) / 2, y: Math.min(Math.max(ya + 11, pt + 11), H - pb - 3), 'font-size': 9, fill: '#333',
                 'text-anchor': 'middle' }, svg).textContent = bx.name;
  });
  // the h0 band about the ownship, every vehicle's path (faint) and travelled part (solid)
  var up = [], dn = [];
  S.forEach(function (row) { var q = row[0]; if (q) { up.push(X(q[0]).toFixed(1) + ',' + Y(q[1] + h0).toFixed(1)); dn.unshift(X(q[0]).toFixed(1) + ',' + Y(q[1] - h0).toFixed(1)); } });
  if (up.length) sv('polygon', { points: up.concat(dn).join(' '), fill: '#1f5fa8', 'fill-opacity': 0.12, stroke: 'none', id: 'side-h0-band' }, svg);
  var trav = [], marks = [];
  for (var i = 0; i < nV; i++) {
    var col = COLORS[i % COLORS.length], pts = [];
    S.forEach(function (row) { var q = row[i]; if (q) pts.push(X(q[0]).toFixed(1) + ',' + Y(q[1]).toFixed(1)); });
    sv('polyline', { points: pts.join(' '), fill: 'none', stroke: col, 'stroke-width': 1, opacity: 0.35 }, svg);
    trav.push(sv('polyline', { points: '', fill: 'none', stroke: col, 'stroke-width': i === 0 ? 2.2 : 1.5 }, svg));
  }
  for (var k = nV - 1; k >= 0; k--)
    marks[k] = sv('circle', { r: k === 0 ? 5 : 4, fill: COLORS[k % COLORS.length], stroke: '#fff', 'stroke-width': 1.2,
                             'class': 'side-marker', 'data-vehicle': k }, svg);
  var stepZ = niceStep(z1 - z0, 4), stepS = niceStep(s1 - s0, 6);
  for (var z = Math.ceil(z0 / stepZ) * stepZ; z <= z1; z += stepZ)
    sv('text', { x: pl - 4, y: Y(z) + 3, 'font-size': 10, 'text-anchor': 'end' }, svg).textContent = +z.toFixed(6);
  for (var s_ = Math.ceil(s0 / stepS) * stepS; s_ <= s1; s_ += stepS)
    sv('text', { x: X(s_), y: H - pb + 12, 'font-size': 10, 'text-anchor': 'middle' }, svg).textContent = +s_.toFixed(6);
  sv('text', { x: pl, y: 11, 'font-size': 10, fill: '#555c66' }, svg).textContent =
    'side view: altitude (m' + (ref ? ', ' + ref : '') + ') against distance along the ownship\u2019s route (m); shaded: ownship \u00B1 h0 = ' + h0 + ' m; boxes: zones\u2019 vertical limits';
  return {
    show: function (k) {
      for (var i = 0; i < nV; i++) {
        var pts = [];
        for (var q = 0; q <= k; q++) { var p = S[q][i]; if (p) pts.push(X(p[0]).toFixed(1) + ',' + Y(p[1]).toFixed(1)); }
        trav[i].setAttribute('points', pts.join(' '));
        var c = S[k][i];
        marks[i].style.display = c ? '' : 'none';
        if (c) { marks[i].setAttribute('cx', X(c[0]).toFixed(1)); marks[i].setAttribute('cy', Y(c[1]).toFixed(1)); }
      }
    }
  };
}
function niceStep(span, n) {
  var raw = Math.max(span, 1e-9) / n, mag = Math.pow(10, Math.floor(Math.log10(raw)));
  var steps = [1, 2, 5, 10];
  for (var i = 0; i < steps.length; i++) if (steps[i] * mag >= raw) return steps[i] * mag;
  return 10 * mag;
}
function setupPlayer() {
  $('replay-slider').addEventListener('input', function (e) { if (player) { stop(); player.show(Number(e.target.value)); } });
  $('replay-play').addEventListener('click', function () {
    if (!player) return;
    if (timer !== null) { stop(); return; }
    if (Number($('replay-slider').value) >= player.frames - 1) { $('replay-slider').value = 0; player.show(0); }
    $('replay-play').textContent = '\u275A\u275A pause';
    var last = null;
    var tick = function (ts) {
      if (last === null) last = ts;
      var more = player.step((ts - last) / 1000); last = ts;
      if (more && timer !== null) timer = requestAnimationFrame(tick); else stop();
    };
    timer = requestAnimationFrame(tick);
  });
  $('viewer-close').addEventListener('click', function () { stop(); $('viewer').hidden = true; st.current = null; renderBody(); });
}
// a link such as report.html#replay=table2/dgc/49&t=12.5 opens that run at that time
function fromHash() {
  var m = /[#&]replay=([^&]+)(?:&t=([0-9.]+))?/.exec(location.hash);
  if (!m) return;
  var key = decodeURIComponent(m[1]);
  for (var i = 0; i < ROWS.length; i++) {
    if (rowKey(ROWS[i]) !== key) continue;
    if (i >= NRES && !st.showRef) { st.showRef = true; $('f-ref').checked = true; renderBody(); }
    openRun(i, m[2] !== undefined ? Number(m[2]) : null);
    return;
  }
}
setupTable();
setupPlayer();
fromHash();
window.addEventListener('hashchange', fromHash);
document.body.setAttribute('data-ready', '1');
})();
