// The page of `cloudcurves serve`: loads the cloud, lets the designer draw curves on it (clicks
// are camera rays projected by the server, method.md A.4), tune them, export them, and keeps the design
// in the server and in localStorage. See docs/web.md.
import { api, ApiError, binary, LatestWins, request } from './api.js';
import { Viewer } from './viewer.js';
import { initFeatures } from './features.js';
import { curveColour } from './colours.js';
import { showLegend } from './legend.js';
import { initLayout } from './layout.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const MAX_POINTS = Math.max(1000, Number(params.get('max')) || 2000000);

const state = {
  info: null,
  curves: [],         // in list order
  activeId: null,
  selectedVertex: -1,
  shownPoints: 0,
};
let viewer = null;
let clickChain = Promise.resolve();
let statusTimer = 0;

function status(text, error = false, ms = 4000) {
  const el = $('status');
  el.textContent = text;
  el.classList.toggle('error', error);
  clearTimeout(statusTimer);
  if (ms) statusTimer = setTimeout(() => (el.textContent = ''), ms);
}

function reportError(e, what) {
  const where = e instanceof ApiError && e.path ? ` (at ${e.path})` : '';
  status(`${what}: ${e.message}${where}`, true, 6000);
  console.warn(what, e);
}

// ---------------------------------------------------------------------------------------------
// Curves

const storageKey = () => `cloudcurves:design:${state.info.name}:${state.info.points}`;

function activeCurve() {
  return state.curves.find((c) => c.id === state.activeId) || null;
}

function bodyOf(c) {
  return { id: c.id, vertices: c.vertices, directions: c.directions, mode: c.mode, gamma: c.gamma, degree: c.degree };
}

// The smallest free "curveN" of this page; another tab may hold it too, and then the server
// answers 409 and syncCurve takes the next one.
function newId(taken = []) {
  const used = new Set([...state.curves.map((c) => c.id), ...taken]);
  for (let i = 1; ; ++i) if (!used.has(`curve${i}`)) return `curve${i}`;
}

function makeCurve(fields) {
  const c = {
    id: fields.id,
    get colour() {
      return curveColour(this.id);  // stable: the same id has the same colour after a reload or a load
    },
    vertices: fields.vertices || [],
    directions: fields.directions || [],
    hits: fields.handles || (fields.vertices || []).map(() => null),
    mode: fields.mode || $('mode').value,
    gamma: fields.gamma ?? Number($('gamma').value),
    degree: fields.degree ?? Number($('degree').value),
    points: fields.points || [],
    status: fields.status || 'incomplete',
    message: fields.message || '',
    length: fields.length || 0,
    revision: fields.revision || 0,
    created: Boolean(fields.created),
    removed: false,
  };
  c.sync = new LatestWins((req) => syncCurve(c, req), { minInterval: 25 });
  return c;
}

// One request of a curve's queue: create, update or delete on the server.
async function syncCurve(c, req) {
  try {
    if (req.kind === 'delete') {
      if (c.created) await api('DELETE', `/api/curves/${encodeURIComponent(c.id)}`);
      return;
    }
    let r;
    if (c.created) {
      try {
        r = await api('PUT', `/api/curves/${encodeURIComponent(c.id)}`, req.body);
      } catch (e) {
        if (!(e instanceof ApiError && e.status === 404)) throw e;
        c.created = false;  // deleted elsewhere (another tab, a server restart): create it again
      }
    }
    const taken = [];
    while (!c.created) {
      try {
        r = await api('POST', '/api/curves', bodyOf(c));
        c.created = true;
      } catch (e) {
        if (!(e instanceof ApiError && e.status === 409) || taken.length > 50) throw e;
        taken.push(c.id);
        viewer.removeCurve(c.id);
        if (state.activeId === c.id) state.activeId = null;
        c.id = newId(taken);  // named by another tab meanwhile
        if (state.activeId === null) state.activeId = c.id;
        renderList();
      }
    }
    applyResult(c, r);
  } catch (e) {
    reportError(e, `curve ${c.id}`);
  }
}

// A response drawn from an older request than the one shown is dropped.
function applyResult(c, r) {
  if (c.removed || r.revision <= c.revision) return;
  c.revision = r.revision;
  c.points = r.points;
  c.status = r.status;
  c.message = r.message;
  c.length = r.length;
  redrawCurve(c);
  renderList();
  persist();
}

function pushSync(c) {
  c.sync.push({ body: bodyOf(c) });
  persist();
}

function persist() {
  if (!state.info) return;
  try {
    const design = { polylines: state.curves.map(bodyOf), saved: new Date().toISOString() };
    localStorage.setItem(storageKey(), JSON.stringify(design));
  } catch (e) {
    // storage full or disabled: the server still has the design
  }
}

function redrawCurve(c) {
  viewer.setCurve(c, c.id === state.activeId, c.id === state.activeId ? state.selectedVertex : -1);
  if (c.id === state.activeId) renderCurveStats(c);
}

function redrawAll() {
  for (const c of state.curves) redrawCurve(c);
}

function renderCurveStats(c) {
  const parts = [`${c.vertices.length} vertices`];
  if (c.points.length) parts.push(`${c.points.length} points`, `length ${c.length.toPrecision(4)}`);
  if (c.status !== 'complete') parts.push(c.status);
  $('curve-stats').textContent = parts.join(' · ');
  $('curve-stats').title = c.message || '';
}

function renderList() {
  const ul = $('curve-list');
  ul.replaceChildren();
  for (const c of state.curves) {
    const li = document.createElement('li');
    li.className = c.id === state.activeId ? 'active' : '';
    li.dataset.id = c.id;
    const sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = c.colour;
    const name = document.createElement('span');
    name.textContent = c.id;
    const meta = document.createElement('span');
    meta.className = 'meta';
    meta.textContent = `${c.vertices.length} v · ${c.status}`;
    li.append(sw, name, meta);
    li.addEventListener('click', () => activate(c.id));
    ul.append(li);
  }
  const c = activeCurve();
  $('delete-curve').disabled = !c;
  $('delete-vertex').disabled = !c || state.selectedVertex < 0;
  if (c) renderCurveStats(c);
  else $('curve-stats').textContent = '';
}

function syncControls(c) {
  $('mode').value = c.mode;
  $('gamma').value = c.gamma;
  $('gamma-value').textContent = Number(c.gamma).toFixed(2);
  $('degree').value = String(c.degree);
}

function activate(id) {
  const before = activeCurve();
  state.activeId = id;
  state.selectedVertex = -1;
  if (before) redrawCurve(before);
  const c = activeCurve();
  if (c) {
    syncControls(c);
    redrawCurve(c);
  }
  renderList();
}

function newCurve() {
  const c = makeCurve({ id: newId() });
  state.curves.push(c);
  activate(c.id);
  pushSync(c);
  return c;
}

function deleteCurve(c) {
  c.removed = true;
  c.sync.push({ kind: 'delete' });
  state.curves = state.curves.filter((x) => x !== c);
  viewer.removeCurve(c.id);
  if (state.activeId === c.id) state.activeId = state.curves.length ? state.curves[state.curves.length - 1].id : null;
  state.selectedVertex = -1;
  redrawAll();
  renderList();
  persist();
}

// Replaces the page's curves by the server's (after a load or on start).
function adopt(list) {
  for (const c of state.curves) viewer.removeCurve(c.id);
  state.curves = list.map((r) => makeCurve({ ...r, created: true }));
  state.activeId = state.curves.length ? state.curves[state.curves.length - 1].id : null;
  state.selectedVertex = -1;
  const c = activeCurve();
  if (c) syncControls(c);
  redrawAll();
  renderList();
  persist();
}

// ---------------------------------------------------------------------------------------------
// Clicks, drags and keys on the view

// Projects the pixel through `camera` (captured when the pointer event happened).
async function projectPixel(camera, x, y) {
  const r = await api('POST', '/api/project', { camera, pixels: [[x, y]] });
  return { hit: r.points[0].p, ray: r.rays[0], status: r.points[0].status };
}

async function addVertex(camera, x, y) {
  let res;
  try {
    res = await projectPixel(camera, x, y);
  } catch (e) {
    reportError(e, 'click');
    return;
  }
  if (!res.hit) {
    status('that click missed the cloud', false, 2000);
    return;
  }
  const c = activeCurve() || newCurve();
  c.vertices.push(res.ray.p);
  c.directions.push(res.ray.n);
  c.hits.push(res.hit);
  state.selectedVertex = c.vertices.length - 1;
  redrawCurve(c);
  renderList();
  pushSync(c);
}

let drag = null;  // {curve, index, start: [x, y], moved}
const dragQueue = new LatestWins(async ({ curve, index, camera, x, y }) => {
  let res;
  try {
    res = await projectPixel(camera, x, y);
  } catch (e) {
    reportError(e, 'drag');
    return;
  }
  if (!res.hit || curve.removed || index >= curve.vertices.length) return;
  curve.vertices[index] = res.ray.p;
  curve.directions[index] = res.ray.n;
  curve.hits[index] = res.hit;
  redrawCurve(curve);
  pushSync(curve);
}, { minInterval: 30 });

function installPointer(canvas) {
  let down = null;
  canvas.addEventListener('pointerdown', (e) => {
    if (e.button !== 0) return;
    const c = activeCurve();
    const index = c ? viewer.pickHandle(c.hits, e.offsetX, e.offsetY) : -1;
    if (index >= 0) {
      drag = { curve: c, index, start: [e.offsetX, e.offsetY], moved: false };
      viewer.controls.enabled = false;
      canvas.setPointerCapture(e.pointerId);
      state.selectedVertex = index;
      redrawCurve(c);
      renderList();
      e.preventDefault();
      return;
    }
    down = { x: e.offsetX, y: e.offsetY, t: performance.now() };
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    if (Math.hypot(e.offsetX - drag.start[0], e.offsetY - drag.start[1]) > 3) drag.moved = true;
    if (drag.moved)
      dragQueue.push({ curve: drag.curve, index: drag.index, camera: viewer.cameraJson(), x: e.offsetX, y: e.offsetY });
  });
  const end = (e) => {
    if (drag) {
      drag = null;
      viewer.controls.enabled = true;
      if (canvas.hasPointerCapture(e.pointerId)) canvas.releasePointerCapture(e.pointerId);
      return;
    }
    if (!down || e.button !== 0) return;
    const moved = Math.hypot(e.offsetX - down.x, e.offsetY - down.y);
    const quick = performance.now() - down.t < 600;
    down = null;
    if (moved <= 4 && quick) {
      const camera = viewer.cameraJson(), x = e.offsetX, y = e.offsetY;
      clickChain = clickChain.then(() => addVertex(camera, x, y));
    }
  };
  canvas.addEventListener('pointerup', end);
  canvas.addEventListener('pointercancel', (e) => {
    down = null;
    end(e);
  });
}

function deleteSelectedVertex() {
  const c = activeCurve();
  if (!c || state.selectedVertex < 0 || state.selectedVertex >= c.vertices.length) return;
  for (const a of [c.vertices, c.directions, c.hits]) a.splice(state.selectedVertex, 1);
  state.selectedVertex = Math.min(state.selectedVertex, c.vertices.length - 1);
  redrawCurve(c);
  renderList();
  pushSync(c);
}

function installKeys() {
  window.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
    if (e.key === 'Delete' || e.key === 'Backspace') {
      deleteSelectedVertex();
      e.preventDefault();
    } else if (e.key === 'n' || e.key === 'N') {
      newCurve();
    } else if (e.key === 'f' || e.key === 'F') {
      viewer.fit();
    } else if (e.key === 'Escape') {
      state.selectedVertex = -1;
      const c = activeCurve();
      if (c) redrawCurve(c);
      renderList();
    }
  });
}

// ---------------------------------------------------------------------------------------------
// Panel controls

function installControls() {
  $('new-curve').addEventListener('click', () => newCurve());
  $('delete-curve').addEventListener('click', () => {
    const c = activeCurve();
    if (c) deleteCurve(c);
  });
  $('delete-vertex').addEventListener('click', deleteSelectedVertex);
  $('mode').addEventListener('change', () => {
    const c = activeCurve();
    if (!c) return;
    c.mode = $('mode').value;
    pushSync(c);
  });
  $('gamma').addEventListener('input', () => {
    const g = Number($('gamma').value);
    $('gamma-value').textContent = g.toFixed(2);
    const c = activeCurve();
    if (!c) return;
    c.gamma = g;
    pushSync(c);
  });
  $('degree').addEventListener('change', () => {
    const c = activeCurve();
    if (!c) return;
    c.degree = Number($('degree').value);
    pushSync(c);
  });
  $('point-size').addEventListener('input', () => viewer.setPointSize(Number($('point-size').value)));
  $('shading').addEventListener('input', () => {
    viewer.shading.strength = Number($('shading').value);
    viewer.needsRender = true;
  });
  $('fit-view').addEventListener('click', () => viewer.fit());
  $('colour-by').addEventListener('change', () => colourBy($('colour-by').value));

  for (const b of document.querySelectorAll('button.export')) b.addEventListener('click', () => exportCurves(b.dataset.format));
  $('save-design').addEventListener('click', saveDesign);
  $('load-design').addEventListener('click', () => $('design-file').click());
  $('design-file').addEventListener('change', async () => {
    const file = $('design-file').files[0];
    $('design-file').value = '';
    if (file) await loadDesign(await file.text(), file.name);
  });
}

// Called when a feature job finishes: the curvature colouring shows the new estimate.
export function featuresUpdated() {
  if ($('colour-by').value === 'field:curvature') colourBy('field:curvature');
}

async function colourBy(what) {
  try {
    if (what === 'height') viewer.colourByHeight(2);
    else if (what === 'clay') viewer.colourByClay();
    else if (what === 'rgb') viewer.colourByRgb(new Uint8Array(await binary(`/api/colours?max=${state.shownPoints}`)));
    else if (what.startsWith('field:')) {
      const name = what.slice(6);
      viewer.colourByField(new Float32Array(await binary(`/api/field?name=${encodeURIComponent(name)}&max=${state.shownPoints}`)), name);
    }
  } catch (e) {
    reportError(e, 'colour');
  }
}

function download(blob, name) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

async function exportCurves(format) {
  await Promise.all(state.curves.map((c) => c.sync.idle()));
  const res = await request(`/api/export?format=${format}`);
  if (!res.ok) {
    let message = `HTTP ${res.status}`;
    try {
      message = (await res.json()).error;
    } catch (e) {
      // not JSON
    }
    status(`export: ${message}`, true);
    return;
  }
  download(await res.blob(), `curves.${format}`);
  status(`exported curves.${format}`);
}

async function saveDesign() {
  try {
    await Promise.all(state.curves.map((c) => c.sync.idle()));
    const design = await api('GET', '/api/design');
    download(new Blob([JSON.stringify(design, null, 1)], { type: 'application/json' }), 'design.json');
    status('saved design.json');
  } catch (e) {
    reportError(e, 'save');
  }
}

async function loadDesign(text, name) {
  let design;
  try {
    design = JSON.parse(text);
  } catch (e) {
    status(`${name}: not JSON (${e.message})`, true);
    return;
  }
  try {
    await Promise.all(state.curves.map((c) => c.sync.idle()));
    const r = await api('PUT', '/api/design', design);
    adopt(r.curves);
    status(`loaded ${r.curves.length} curve(s) from ${name}`);
  } catch (e) {
    reportError(e, name);
  }
}

// ---------------------------------------------------------------------------------------------
// Start

async function restoreCurves() {
  const server = await api('GET', '/api/curves');
  if (server.curves.length) {
    adopt(server.curves);
    return;
  }
  let saved = null;
  try {
    saved = JSON.parse(localStorage.getItem(storageKey()) || 'null');
  } catch (e) {
    saved = null;
  }
  if (saved && Array.isArray(saved.polylines) && saved.polylines.length) {
    try {
      const r = await api('PUT', '/api/design', { polylines: saved.polylines });
      adopt(r.curves);
      status(`restored ${r.curves.length} curve(s) from this browser's storage`);
    } catch (e) {
      reportError(e, 'restoring the saved design');
    }
  }
}

// The drawing menus from /api/info: the library's mode names with their labels, and its
// defaults, so that the page never spells a name of its own.
function fillDrawMenus(info) {
  const mode = $('mode');
  for (const name of info.modes) mode.add(new Option((info.mode_labels && info.mode_labels[name]) || name, name));
  mode.value = info.defaults.mode;
  $('gamma').value = String(info.defaults.gamma);
  $('gamma-value').textContent = Number(info.defaults.gamma).toFixed(2);
  $('degree').value = String(info.defaults.degree);
}

async function main() {
  viewer = new Viewer($('canvas'));
  viewer.onLegend = showLegend;
  const layout = initLayout({ onResize: () => viewer.resize() });
  const info = await api('GET', '/api/info');
  state.info = info;
  fillDrawMenus(info);
  $('cloud-info').textContent = `${info.name} · ${info.points.toLocaleString()} points · spacing ${info.spacing.toPrecision(3)}`;
  document.title = `cloudcurves · ${info.name}`;
  status('loading points…', false, 0);
  const buffer = await binary(`/api/points?max=${MAX_POINTS}`);
  const positions = new Float32Array(buffer);
  state.shownPoints = positions.length / 3;
  viewer.setCloud(positions, info);
  viewer.setPointSize(Number($('point-size').value));
  $('points-shown').textContent = state.shownPoints < info.points
    ? `${state.shownPoints.toLocaleString()} of ${info.points.toLocaleString()} shown` : '';
  const sel = $('colour-by');
  if (info.colours) sel.add(new Option('scan colours', 'rgb'));
  for (const f of info.fields) sel.add(new Option(f, `field:${f}`));
  if (info.features && info.features.available && !info.fields.includes('curvature'))
    sel.add(new Option('curvature (after feature lines)', 'field:curvature'));
  status('', false);

  installPointer($('canvas'));
  installKeys();
  installControls();
  await restoreCurves();
  renderList();
  await initFeatures({ viewer, status, reportError, onLines: featuresUpdated });

  layout.fit();
  window.cloudcurves.ready = true;
  document.body.dataset.ready = 'true';
}

// For the browser tests and the console: the state and a few helpers.
window.cloudcurves = {
  ready: false,
  state,
  get viewer() {
    return viewer;
  },
  activeCurve,
  screenOf: (p) => viewer.screenOf(p),
  idle: async () => {
    await clickChain;
    await dragQueue.idle();
    await Promise.all(state.curves.map((c) => c.sync.idle()));
  },
};

main().catch((e) => {
  reportError(e, 'start');
  status(`start: ${e.message}`, true, 0);  // stays: the page cannot go on
  document.body.dataset.ready = 'error';
});
