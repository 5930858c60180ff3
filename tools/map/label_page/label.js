// The labelling page (docs/labelling.md): the recording's views, polygons drawn over them, the labels
// file they make, warnings about what those labels will do, and the map they build.
'use strict';

const TOKEN = new URLSearchParams(location.search).get('token') || '';
const $ = (id) => document.getElementById(id);

const app = {
  rec: null,          // /api/recording
  labels: null,       // the labels file as JSON (edited in place)
  revision: 0,
  node: 0, view: 0,   // the view open
  tool: 'polygon',
  drawing: [],        // polygon vertices being drawn (image px)
  drag: null,         // box start
  mouse: null,        // last mouse position (image px)
  selected: -1,       // index of the selected object in the open view
  zoom: 1,
  image: null,        // the open view's image
  undo: [], redo: [],
  dirty: false,
};

function api(path, options) {
  const o = Object.assign({headers: {}}, options || {});
  o.headers['X-Hybridloc-Token'] = TOKEN;
  if (o.body !== undefined) o.headers['Content-Type'] = 'application/json';
  return fetch(path, o).then(async (r) => {
    let body = null;
    try { body = await r.json(); } catch (e) { body = {error: 'the server answered ' + r.status}; }
    return {status: r.status, body: body};
  });
}

function showError(text) {
  const e = $('error');
  e.textContent = text || '';
  e.hidden = !text;
}

function setStatus(text) { $('status').textContent = text; }

// ---- the labels file -------------------------------------------------------------------------

function labelNode(name, create) {
  let n = app.labels.nodes.find((x) => x.name === name);
  if (!n && create) { n = {name: name, views: []}; app.labels.nodes.push(n); }
  return n;
}

function viewObjects(nodeIndex, view, create) {
  const n = labelNode(app.rec.nodes[nodeIndex].name, create);
  if (!n) return [];
  if (!n.views) n.views = [];
  let v = n.views.find((x) => x.view === view);
  if (!v && create) { v = {view: view, objects: []}; n.views.push(v); }
  return v ? v.objects : [];
}

function currentObjects(create) { return viewObjects(app.node, app.view, create); }

function allLabels() {
  const set = new Set();
  for (const n of app.labels.nodes) for (const v of n.views || []) for (const o of v.objects) set.add(o.label);
  return [...set].filter((x) => x).sort();
}

// Drops empty views and nodes (nothing else changes: origin and regions stay as loaded).
function cleanedLabels() {
  const copy = JSON.parse(JSON.stringify(app.labels));
  copy.nodes = copy.nodes.map((n) => Object.assign(n, {views: (n.views || []).filter((v) => v.objects.length)}))
      .filter((n) => n.views.length || n.region_mm);
  return copy;
}

function change(fn) {
  app.undo.push(JSON.stringify(app.labels.nodes));
  app.redo = [];
  fn();
  app.dirty = true;
  refresh();
}

function undoRedo(from, to) {
  if (!from.length) return;
  to.push(JSON.stringify(app.labels.nodes));
  app.labels.nodes = JSON.parse(from.pop());
  app.selected = -1;
  app.dirty = true;
  refresh();
}

// ---- geometry ----------------------------------------------------------------------------------

function inside(poly, u, v) {  // even-odd rule, as the map builder (labels_file.h)
  let c = false;
  for (let i = 0, j = poly.length - 1; i < poly.length; j = i++) {
    const [xi, yi] = poly[i], [xj, yj] = poly[j];
    if ((yi > v) !== (yj > v) && u < ((xj - xi) * (v - yi)) / (yj - yi) + xi) c = !c;
  }
  return c;
}

function featuresOf(nodeIndex, view) { return app.rec.nodes[nodeIndex].views[view].features; }

function countInside(poly, nodeIndex, view) {
  return featuresOf(nodeIndex, view).filter((f) => inside(poly, f[0], f[1])).length;
}

function segmentsCross(a, b, c, d) {
  const s = (p, q, r) => Math.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]));
  return s(a, b, c) * s(a, b, d) < 0 && s(c, d, a) * s(c, d, b) < 0;
}

function polygonsOverlap(p, q) {
  if (p.some((x) => inside(q, x[0], x[1])) || q.some((x) => inside(p, x[0], x[1]))) return true;
  for (let i = 0; i < p.length; i++) {
    for (let j = 0; j < q.length; j++) {
      if (segmentsCross(p[i], p[(i + 1) % p.length], q[j], q[(j + 1) % q.length])) return true;
    }
  }
  return false;
}

// ---- warnings ----------------------------------------------------------------------------------

function warnings() {
  const out = [], min = app.rec.min_features, where = new Map();
  app.rec.nodes.forEach((node, ni) => node.views.forEach((view, vi) => {
    const objs = viewObjects(ni, vi, false);
    const at = node.name + ' view ' + vi;
    objs.forEach((o, k) => {
      if (!o.label) out.push({kind: 'unnamed', text: 'a polygon at ' + at + ' has no label'});
      else if (!/^[\x21-\x7e]{1,15}$/.test(o.label)) out.push({kind: 'bad-label', text: '"' + o.label + '" at ' + at + ': a label is 1-15 characters, no spaces'});
      const n = countInside(o.polygon_px, ni, vi);
      if (n < min) out.push({kind: 'few', text: '"' + o.label + '" at ' + at + ' holds ' + n + ' features: too few to recognize (the recognizer needs ' + min + ')'});
      if (!where.has(o.label)) where.set(o.label, new Set());
      where.get(o.label).add(node.name);
      for (let m = k + 1; m < objs.length; m++) {
        if (objs[m].label !== o.label && polygonsOverlap(o.polygon_px, objs[m].polygon_px)) {
          out.push({kind: 'overlap', text: '"' + o.label + '" and "' + objs[m].label + '" overlap at ' + at + ': the features in both stay unlabelled'});
        }
      }
    });
    if (!objs.length && view.features.length >= 4 * min) {
      out.push({kind: 'unlabelled', info: true, text: node.name + ' view ' + vi + ' has ' + view.features.length + ' features and no label'});
    }
  }));
  for (const [label, nodes] of where) {
    if (label && nodes.size > 1) {
      out.push({kind: 'twin', text: '"' + label + '" is labelled at ' + [...nodes].join(' and ') + ': it will be a twin (one name, two objects in the map)'});
    }
  }
  return out;
}

// ---- drawing -----------------------------------------------------------------------------------

const COLORS = ['#e6194b', '#3cb44b', '#4363d8', '#f58231', '#911eb4', '#42d4f4', '#f032e6', '#bfef45', '#469990', '#9a6324'];
function colorOf(label) {
  let h = 0;
  for (const c of label || '') h = (h * 31 + c.charCodeAt(0)) >>> 0;
  return COLORS[h % COLORS.length];
}

function drawPolygon(ctx, pts, close) {
  ctx.beginPath();
  pts.forEach((p, i) => (i ? ctx.lineTo(p[0] * app.zoom, p[1] * app.zoom) : ctx.moveTo(p[0] * app.zoom, p[1] * app.zoom)));
  if (close) ctx.closePath();
}

function draw() {
  const canvas = $('canvas'), ctx = canvas.getContext('2d'), z = app.zoom;
  const view = app.rec.nodes[app.node].views[app.view];
  const w = app.image ? app.image.naturalWidth : 640, h = app.image ? app.image.naturalHeight : 480;
  canvas.width = Math.round(w * z);
  canvas.height = Math.round(h * z);
  ctx.fillStyle = '#555';
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  if (app.image) { ctx.imageSmoothingEnabled = z < 1; ctx.drawImage(app.image, 0, 0, canvas.width, canvas.height); }
  const objs = currentObjects(false);
  objs.forEach((o, k) => {
    drawPolygon(ctx, o.polygon_px, true);
    ctx.fillStyle = colorOf(o.label) + '33';
    ctx.fill();
    ctx.lineWidth = k === app.selected ? 3 : 1.5;
    ctx.strokeStyle = colorOf(o.label);
    ctx.stroke();
    ctx.fillStyle = '#fff';
    ctx.font = '13px sans-serif';
    const top = o.polygon_px.reduce((a, p) => (p[1] < a[1] || (p[1] === a[1] && p[0] < a[0]) ? p : a));
    ctx.fillText(o.label || '(no label)', top[0] * z + 3, top[1] * z - 4);
  });
  for (const f of view.features) {
    const o = objs.find((x) => inside(x.polygon_px, f[0], f[1]));
    ctx.fillStyle = o ? colorOf(o.label) : '#ffe600';
    ctx.beginPath();
    ctx.arc(f[0] * z, f[1] * z, 2.5, 0, 2 * Math.PI);
    ctx.fill();
  }
  const pending = pendingPolygon();
  if (pending) {
    drawPolygon(ctx, pending, app.tool === 'box');
    ctx.strokeStyle = '#00e5ff';
    ctx.lineWidth = 2;
    ctx.stroke();
    for (const p of app.drawing) { ctx.fillStyle = '#00e5ff'; ctx.fillRect(p[0] * z - 3, p[1] * z - 3, 6, 6); }
  }
  const shown = pending && pending.length >= 3 ? pending : (objs[app.selected] || {}).polygon_px;
  $('inside').textContent = shown ? countInside(shown, app.node, app.view) + ' features inside (the recognizer needs ' + app.rec.min_features + ')' : '';
}

function pendingPolygon() {
  if (app.tool === 'box' && app.drag && app.mouse) {
    const [a, b] = [app.drag, app.mouse];
    return [[a[0], a[1]], [b[0], a[1]], [b[0], b[1]], [a[0], b[1]]];
  }
  if (app.tool === 'polygon' && app.drawing.length) return app.mouse ? app.drawing.concat([app.mouse]) : app.drawing;
  return null;
}

// ---- the side panels ---------------------------------------------------------------------------

function refresh() {
  draw();
  const list = $('objects');
  list.textContent = '';
  currentObjects(false).forEach((o, k) => {
    const li = document.createElement('li');
    li.textContent = (o.label || '(no label)') + ': ' + countInside(o.polygon_px, app.node, app.view) + ' features';
    li.className = k === app.selected ? 'selected' : '';
    li.onclick = () => { app.selected = k; $('label-input').value = o.label; refresh(); };
    list.appendChild(li);
  });
  const wl = $('warnings');
  wl.textContent = '';
  for (const w of warnings()) {
    const li = document.createElement('li');
    li.textContent = w.text;
    li.className = w.info ? 'info' : '';
    li.dataset.kind = w.kind;
    wl.appendChild(li);
  }
  const dl = $('label-list');
  dl.textContent = '';
  for (const l of allLabels()) { const o = document.createElement('option'); o.value = l; dl.appendChild(o); }
  document.querySelectorAll('.thumb').forEach((t) => {
    t.classList.toggle('current', +t.dataset.node === app.node && +t.dataset.view === app.view);
    t.classList.toggle('labelled', viewObjects(+t.dataset.node, +t.dataset.view, false).length > 0);
  });
  $('undo').disabled = !app.undo.length;
  $('redo').disabled = !app.redo.length;
  $('zoom-level').textContent = Math.round(app.zoom * 100) + '%';
  setStatus(app.dirty ? 'unsaved changes' : 'saved (revision ' + app.revision + ')');
}

function buildNodeList() {
  const box = $('nodes');
  box.textContent = '';
  app.rec.nodes.forEach((node, ni) => {
    const div = document.createElement('div');
    div.className = 'node';
    const h = document.createElement('h3');
    h.textContent = node.name + ' (' + node.views.length + ' views)';
    const grid = document.createElement('div');
    grid.className = 'thumbs';
    node.views.forEach((v, vi) => {
      const t = document.createElement('div');
      t.className = 'thumb';
      t.dataset.node = ni;
      t.dataset.view = vi;
      t.id = 'thumb-' + ni + '-' + vi;
      const img = document.createElement('img');
      img.src = imageUrl(ni, vi, true);
      img.alt = node.name + ' view ' + vi;
      const cap = document.createElement('div');
      cap.textContent = 'pan ' + v.pan_deg.toFixed(0) + '\u00b0 tilt ' + v.tilt_deg.toFixed(0) + '\u00b0';
      t.append(img, cap);
      t.onclick = () => openView(ni, vi);
      grid.appendChild(t);
    });
    div.append(h, grid);
    box.appendChild(div);
  });
}

function imageUrl(ni, vi, thumb) {
  return '/api/image?node=' + encodeURIComponent(app.rec.nodes[ni].name) + '&view=' + vi + (thumb ? '&thumb=1' : '') + '&token=' + TOKEN;
}

function openView(ni, vi) {
  app.node = ni;
  app.view = vi;
  app.drawing = [];
  app.drag = null;
  app.selected = -1;
  const v = app.rec.nodes[ni].views[vi];
  $('view-title').textContent = app.rec.nodes[ni].name + ', view ' + vi + ' (station ' + v.station + '): pan ' + v.pan_deg.toFixed(1) + '\u00b0, tilt ' + v.tilt_deg.toFixed(1) + '\u00b0, ' + v.features.length + ' features';
  const img = new Image();
  img.onload = () => { if (app.node === ni && app.view === vi) { app.image = img; refresh(); } };
  img.onerror = () => { app.image = null; refresh(); };
  img.src = imageUrl(ni, vi, false);
  refresh();
}

// ---- editing -----------------------------------------------------------------------------------

function addObject(poly) {
  const label = $('label-input').value.trim();
  change(() => {
    const objs = currentObjects(true);
    objs.push({label: label, polygon_px: poly.map((p) => [Math.round(p[0] * 10) / 10, Math.round(p[1] * 10) / 10])});
    app.selected = objs.length - 1;
  });
  app.drawing = [];
  if (!label) $('label-input').focus();
}

function closePolygon() {
  if (app.tool === 'polygon' && app.drawing.length >= 3) addObject(app.drawing);
}

function imagePoint(e) {
  const r = $('canvas').getBoundingClientRect();
  return [(e.clientX - r.left) / app.zoom, (e.clientY - r.top) / app.zoom];
}

function onMouseDown(e) {
  const p = imagePoint(e);
  // A new shape: the label box then names it, not the polygon selected before.
  if (app.tool !== 'select' && !app.drawing.length) app.selected = -1;
  if (app.tool === 'box') { app.drag = p; app.mouse = p; return; }
  if (app.tool === 'select') {
    const objs = currentObjects(false);
    app.selected = objs.findIndex((o) => inside(o.polygon_px, p[0], p[1]));
    if (app.selected >= 0) $('label-input').value = objs[app.selected].label;
    refresh();
    return;
  }
  const first = app.drawing[0];
  if (first && app.drawing.length >= 3 && Math.hypot(first[0] - p[0], first[1] - p[1]) * app.zoom < 8) {
    closePolygon();
    return;
  }
  app.drawing.push(p);
  draw();
}

function onMouseUp(e) {
  if (app.tool !== 'box' || !app.drag) return;
  const a = app.drag, b = imagePoint(e);
  app.drag = null;
  if (Math.abs(a[0] - b[0]) > 2 && Math.abs(a[1] - b[1]) > 2) addObject([[a[0], a[1]], [b[0], a[1]], [b[0], b[1]], [a[0], b[1]]]);
  else draw();
}

function deleteSelected() {
  const objs = currentObjects(false);
  if (app.selected < 0 || app.selected >= objs.length) return;
  change(() => { objs.splice(app.selected, 1); app.selected = -1; });
}

function applyLabelToSelected() {
  const objs = currentObjects(false), label = $('label-input').value.trim();
  if (label && app.selected >= 0 && app.selected < objs.length && objs[app.selected].label !== label) {
    change(() => { objs[app.selected].label = label; });
  }
}

function renameEverywhere() {
  const from = $('rename-from').value.trim(), to = $('rename-to').value.trim();
  if (!from || !to || from === to) return;
  change(() => {
    for (const n of app.labels.nodes) for (const v of n.views || []) for (const o of v.objects) if (o.label === from) o.label = to;
  });
}

function setTool(tool) {
  app.tool = tool;
  app.drawing = [];
  app.drag = null;
  document.querySelectorAll('.tool').forEach((b) => b.classList.toggle('active', b.dataset.tool === tool));
  draw();
}

function setZoom(z) { app.zoom = Math.min(8, Math.max(0.25, z)); refresh(); }

function step(d) {
  const views = app.rec.nodes[app.node].views.length;
  let ni = app.node, vi = app.view + d;
  if (vi < 0) { ni = (ni + app.rec.nodes.length - 1) % app.rec.nodes.length; vi = app.rec.nodes[ni].views.length - 1; }
  if (vi >= views) { ni = (ni + 1) % app.rec.nodes.length; vi = 0; }
  openView(ni, vi);
}

function onKey(e) {
  const typing = e.target.tagName === 'INPUT';
  const k = e.key, ctrl = e.ctrlKey || e.metaKey;
  if (ctrl && k.toLowerCase() === 's') { e.preventDefault(); save(); return; }
  if (typing) {
    if (k === 'Enter' && e.target.id === 'label-input') { applyLabelToSelected(); e.target.blur(); }
    return;
  }
  if (ctrl && k.toLowerCase() === 'z') { e.preventDefault(); e.shiftKey ? undoRedo(app.redo, app.undo) : undoRedo(app.undo, app.redo); return; }
  if (ctrl && k.toLowerCase() === 'y') { e.preventDefault(); undoRedo(app.redo, app.undo); return; }
  const keys = {
    Enter: closePolygon, Escape: () => { app.drawing = []; app.drag = null; draw(); },
    Delete: deleteSelected, Backspace: () => (app.drawing.length ? (app.drawing.pop(), draw()) : deleteSelected()),
    p: () => setTool('polygon'), b: () => setTool('box'), s: () => setTool('select'),
    '+': () => setZoom(app.zoom * 1.25), '=': () => setZoom(app.zoom * 1.25), '-': () => setZoom(app.zoom / 1.25),
    '0': () => setZoom(1), '[': () => step(-1), ']': () => step(1),
  };
  if (keys[k]) { e.preventDefault(); keys[k](); }
}

// ---- server round trips ------------------------------------------------------------------------

async function save() {
  const r = await api('/api/labels', {method: 'POST', body: JSON.stringify({revision: app.revision, labels: cleanedLabels()})});
  if (r.status === 200) {
    app.revision = r.body.revision;
    app.dirty = false;
    showError('');
    refresh();
  } else {
    showError('Not saved: ' + r.body.error + (r.status === 409 ? ' (your changes are still here)' : ''));
    setStatus('not saved');
  }
}

async function buildMap() {
  $('map-status').textContent = 'building...';
  const r = await api('/api/map', {method: 'POST', body: JSON.stringify({labels: cleanedLabels()})});
  if (r.status !== 200) { $('map-status').textContent = 'cannot build: ' + r.body.error; return; }
  $('map-status').textContent = r.body.nodes.length + ' nodes, ' + r.body.objects + ' objects, ' + r.body.features + ' features, ' + r.body.scans + ' scans';
  drawMap(r.body);
}

function svg(tag, attrs, parent) {
  const e = document.createElementNS('http://www.w3.org/2000/svg', tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  parent.appendChild(e);
  return e;
}

function drawMap(m) {
  const s = $('map-svg');
  s.textContent = '';
  const xs = [], ys = [];
  for (const n of m.nodes) for (const p of n.scan_mm.concat(n.region_mm, [[n.pose.x_mm, n.pose.y_mm]])) { xs.push(p[0]); ys.push(p[1]); }
  const x0 = Math.min(...xs) - 300, x1 = Math.max(...xs) + 300, y0 = Math.min(...ys) - 300, y1 = Math.max(...ys) + 300;
  s.setAttribute('viewBox', x0 + ' ' + -y1 + ' ' + (x1 - x0) + ' ' + (y1 - y0));
  const unit = Math.max(x1 - x0, y1 - y0) / 500;  // a screen pixel or so
  const list = $('map-objects');
  list.textContent = '';
  m.nodes.forEach((n, i) => {
    const c = COLORS[i % COLORS.length];
    if (n.region_mm.length) svg('polygon', {points: n.region_mm.map((p) => p[0] + ',' + -p[1]).join(' '), fill: c + '22', stroke: c, 'stroke-width': unit}, s);
    for (const p of n.scan_mm) svg('circle', {cx: p[0], cy: -p[1], r: unit * 1.5, fill: c}, s);
  });
  for (const [a, b] of m.edges) {
    const p = m.nodes[a].pose, q = m.nodes[b].pose;
    svg('line', {x1: p.x_mm, y1: -p.y_mm, x2: q.x_mm, y2: -q.y_mm, stroke: '#888', 'stroke-width': unit, 'stroke-dasharray': unit * 4}, s);
  }
  for (const n of m.nodes) {
    const t = n.pose.theta_deg * Math.PI / 180, r = unit * 12;
    svg('circle', {cx: n.pose.x_mm, cy: -n.pose.y_mm, r: unit * 5, fill: '#29405a'}, s);
    svg('line', {x1: n.pose.x_mm, y1: -n.pose.y_mm, x2: n.pose.x_mm + r * Math.cos(t), y2: -(n.pose.y_mm + r * Math.sin(t)), stroke: '#29405a', 'stroke-width': unit * 2}, s);
    svg('text', {x: n.pose.x_mm + unit * 7, y: -n.pose.y_mm - unit * 7, 'font-size': unit * 14}, s).textContent = n.name;
    for (const o of n.objects) {
      svg('rect', {x: o.centroid_mm[0] - unit * 4, y: -o.centroid_mm[1] - unit * 4, width: unit * 8, height: unit * 8, fill: colorOf(o.label)}, s);
      svg('text', {x: o.centroid_mm[0] + unit * 6, y: -o.centroid_mm[1] + unit * 4, 'font-size': unit * 12, fill: colorOf(o.label)}, s).textContent = o.label;
      const li = document.createElement('li');
      li.textContent = n.name + ': ' + o.label + ' (' + o.features + ' features)' + (o.twin_in ? ', twin of the one in ' + o.twin_in : '');
      list.appendChild(li);
    }
  }
}

function showTab(map) {
  $('tab-label').classList.toggle('active', !map);
  $('tab-map').classList.toggle('active', map);
  $('label-pane').hidden = map;
  $('map-pane').hidden = !map;
  $('map-pane').style.display = map ? 'flex' : 'none';
  $('label-pane').style.display = map ? 'none' : 'flex';
  if (map) buildMap();
}

async function start() {
  const rec = await api('/api/recording');
  if (rec.status !== 200) { showError('The recording cannot be read: ' + rec.body.error); return; }
  app.rec = rec.body;
  $('source').textContent = app.rec.recording + ' (' + app.rec.source + ') \u2192 ' + app.rec.labels_path;
  const lab = await api('/api/labels');
  app.revision = lab.body.revision || 0;
  if (lab.body.error) {
    showError('The labels file cannot be read: ' + lab.body.error + '\nStarting from no labels; saving replaces the file (the old one is kept as .bak).');
    app.labels = {format: 'hybridloc-labels', version: 1, nodes: []};
  } else {
    app.labels = lab.body.labels;
    if (!app.labels.nodes) app.labels.nodes = [];
  }
  buildNodeList();
  document.querySelectorAll('.tool').forEach((b) => { b.onclick = () => setTool(b.dataset.tool); });
  $('undo').onclick = () => undoRedo(app.undo, app.redo);
  $('redo').onclick = () => undoRedo(app.redo, app.undo);
  $('delete').onclick = deleteSelected;
  $('zoom-in').onclick = () => setZoom(app.zoom * 1.25);
  $('zoom-out').onclick = () => setZoom(app.zoom / 1.25);
  $('rename').onclick = renameEverywhere;
  $('save').onclick = save;
  $('build-map').onclick = buildMap;
  $('tab-label').onclick = () => showTab(false);
  $('tab-map').onclick = () => showTab(true);
  $('label-input').addEventListener('change', applyLabelToSelected);
  const c = $('canvas');
  c.addEventListener('mousedown', onMouseDown);
  c.addEventListener('mouseup', onMouseUp);
  c.addEventListener('mousemove', (e) => { app.mouse = imagePoint(e); if (app.drawing.length || app.drag) draw(); });
  c.addEventListener('mouseleave', () => { app.mouse = null; draw(); });
  c.addEventListener('wheel', (e) => { if (e.ctrlKey) { e.preventDefault(); setZoom(app.zoom * (e.deltaY < 0 ? 1.25 : 0.8)); } });
  document.addEventListener('keydown', onKey);
  window.addEventListener('beforeunload', (e) => { if (app.dirty) e.preventDefault(); });
  document.body.dataset.ready = '1';
  if (app.rec.nodes.length && app.rec.nodes[0].views.length) openView(0, 0);
  else showError('The recording has no views to label.');
}

start().catch((e) => showError('The page failed: ' + e));
