// The page of `cloudcurves serve`: loads the cloud, lets the designer draw curves on it (clicks
// are camera rays projected by the server, method.md A.4), tune them, export them, and keeps the design
// in the server and in localStorage. See docs/web.md.
import { api, ApiError, binary, LatestWins, request, setCloudId } from './api.js';
import { Viewer } from './viewer.js';
import { initFeatures } from './features.js';
import { History, sameCurve, snapshotCurve } from './history.js';
import { installShortcuts } from './shortcuts.js';
import { cloudUnits, displayUnit, formatLength, initUnits, setDisplayUnit, UNIT_CHOICES } from './units.js';
import { cameraRayThrough, findSnap, showSnapCue } from './snap.js';
import { insertionIndex } from './insert.js';
import { axisPlane, parseVector } from './mirror.js';
import { initCloudOpen, askDiscard } from './cloud_open.js';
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
  unsaved: false,     // curves changed since the last Save design (or Load design)
};
let features = null;  // the feature panel (features.js)
let opener = null;    // the Open cloud control (cloud_open.js)
let viewer = null;
let clickChain = Promise.resolve();
let restoreChain = Promise.resolve();  // undo/redo requests that must follow the curves' own
const history = new History(() => state.curves);
const retired = new Map();  // id -> curve object deleted from the list, revived by undo/redo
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
  return { id: c.id, vertices: c.vertices, directions: c.directions, mode: c.mode, gamma: c.gamma, degree: c.degree,
    closed: Boolean(c.closed), name: c.name || c.id, hidden: Boolean(c.hidden) };
}

// The smallest free "curveN" of this page; another tab may hold it too, and then the server
// answers 409 and syncCurve takes the next one.
function newId(taken = []) {
  const used = new Set([...state.curves.map((c) => c.id), ...retired.keys(), ...taken]);  // undo may revive those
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
    closed: Boolean(fields.closed),
    name: fields.name || fields.id,
    hidden: Boolean(fields.hidden),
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
  state.unsaved = true;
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
  if (c.hidden) {  // not drawn, not picked (exports keep it)
    viewer.removeCurve(c.id);
    if (c.id === state.activeId) renderCurveStats(c);
    return;
  }
  viewer.setCurve(c, c.id === state.activeId, c.id === state.activeId ? state.selectedVertex : -1);
  if (c.id === state.activeId) renderCurveStats(c);
}

function redrawAll() {
  for (const c of state.curves) redrawCurve(c);
}

function renderCurveStats(c) {
  const parts = [`${c.vertices.length} vertices`];
  if (c.points.length) parts.push(`${c.points.length} points`, `length ${formatLength(c.length)}`);
  if (c.closed) parts.push('closed');
  if (c.hidden) parts.push('hidden');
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
    li.classList.toggle('hidden-curve', Boolean(c.hidden));
    const eye = document.createElement('button');
    eye.className = 'eye';
    eye.textContent = c.hidden ? '○' : '◉';  // shapes every font has (no emoji font in some browsers)
    eye.title = c.hidden ? 'Show this curve (H)' : 'Hide this curve (H): not drawn, not picked, still exported';
    eye.dataset.action = 'toggle-hidden';
    eye.addEventListener('click', (e) => {
      e.stopPropagation();
      toggleHidden(c);
    });
    const name = document.createElement('span');
    name.className = 'name';
    name.textContent = c.name || c.id;
    name.title = `${c.name || c.id} (id ${c.id}); double-click or F2 to rename`;
    name.addEventListener('dblclick', () => startRename(c));
    const meta = document.createElement('span');
    meta.className = 'meta';
    const drawn = c.points.length >= 2 ? `${formatLength(c.length)}${c.status === 'complete' ? '' : ` · ${c.status}`}` : c.status;
    meta.textContent = `${c.vertices.length} v · ${drawn}`;
    li.append(eye, sw, name, meta);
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
  $('closed').checked = Boolean(c.closed);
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
  retired.set(c.id, c);
  c.removed = true;
  c.sync.push({ kind: 'delete' });
  state.curves = state.curves.filter((x) => x !== c);
  viewer.removeCurve(c.id);
  if (state.activeId === c.id) state.activeId = state.curves.length ? state.curves[state.curves.length - 1].id : null;
  state.selectedVertex = -1;
  state.unsaved = true;
  redrawAll();
  renderList();
  persist();
}

// Replaces the page's curves by the server's (after a load or on start).
function adopt(list) {
  history.clear();
  retired.clear();
  updateUndoButtons();
  for (const c of state.curves) c.removed = true;  // answers still on their way are dropped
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
// Undo/redo (history.js) and the curve edits beyond vertices: closed, rename, hide, mirror

// One edit as one history step: fn() changes the curves (and queues their requests).
function edit(label, fn) {
  const result = history.record(label, fn);
  updateUndoButtons();
  return result;
}

function updateUndoButtons() {
  $('undo').disabled = !history.canUndo && !history.open;
  $('redo').disabled = !history.canRedo;
}

function assignSnapshot(c, s) {
  c.vertices = s.vertices.map((v) => v.slice());
  c.directions = s.directions.map((v) => v.slice());
  c.hits = s.hits.map((h) => (h ? h.slice() : null));
  for (const k of ['mode', 'gamma', 'degree', 'closed', 'name', 'hidden']) c[k] = s[k];
}

// Makes the page's curves, and through their requests the server's, equal to a snapshot list:
// deleted curves are deleted, revived ones put back (their own request queue, so a delete still
// under way cannot overtake them), changed ones sent. The server lists curves in creation order;
// when putting one back would leave the server's order unlike the snapshot's, the whole design is
// sent once the requests have landed (PUT /api/design), so GET /api/curves equals the state then.
function restore(target) {
  const current = new Map(state.curves.map((c) => [c.id, c]));
  const wanted = new Set(target.map((s) => s.id));
  const kept = state.curves.filter((c) => wanted.has(c.id)).map((c) => c.id);
  for (const c of state.curves) if (!wanted.has(c.id)) deleteCurve(c);
  const list = [], revived = [];
  for (const s of target) {
    let c = current.get(s.id);
    if (!c) {
      c = retired.get(s.id) || makeCurve({ id: s.id });
      retired.delete(s.id);
      c.removed = false;
      assignSnapshot(c, s);
      revived.push(c);
    } else if (!sameCurve(snapshotCurve(c), s)) {
      assignSnapshot(c, s);
      c.sync.push({ body: bodyOf(c) });
    }
    list.push(c);
  }
  state.curves = list;
  for (const c of revived) c.sync.push({ body: bodyOf(c) });
  const serverOrder = [...kept, ...revived.map((c) => c.id)];
  if (serverOrder.join('\n') !== target.map((s) => s.id).join('\n')) {
    restoreChain = restoreChain.then(async () => {
      await Promise.all(state.curves.map((c) => c.sync.idle()));
      try {
        const r = await api('PUT', '/api/design', { polylines: state.curves.map(bodyOf) });
        for (const rc of r.curves) {
          const c = state.curves.find((x) => x.id === rc.id);
          if (c) {
            c.created = true;
            applyResult(c, rc);
          }
        }
      } catch (e) {
        reportError(e, 'undo');
      }
    });
  }
  if (!state.curves.some((c) => c.id === state.activeId))
    state.activeId = state.curves.length ? state.curves[state.curves.length - 1].id : null;
  state.selectedVertex = -1;
  const a = activeCurve();
  if (a) syncControls(a);
  redrawAll();
  renderList();
  persist();
}

function undo() {
  history.commit();  // a drag or slider drag still open ends here
  const step = history.undo();
  if (step) {
    restore(step.curves);
    status(`undid: ${step.label}`, false, 2000);
  }
  updateUndoButtons();
}

function redo() {
  history.commit();
  const step = history.redo();
  if (step) {
    restore(step.curves);
    status(`redid: ${step.label}`, false, 2000);
  }
  updateUndoButtons();
}

function toggleHidden(c = activeCurve()) {
  if (!c) return;
  edit(c.hidden ? 'show curve' : 'hide curve', () => {
    c.hidden = !c.hidden;
    pushSync(c);
  });
  redrawCurve(c);
  renderList();
}

function setClosed(c, closed) {
  if (!c || Boolean(c.closed) === closed) return;
  edit(closed ? 'close curve' : 'open curve', () => {
    c.closed = closed;
    pushSync(c);
  });
  syncControls(c);
  renderList();
}

// At most 64 characters, no control characters (the server's rule); empty: the id.
function cleanName(text, c) {
  const name = Array.from(String(text).replace(/[\u0000-\u001f\u007f-\u009f]/g, '').trim()).slice(0, 64).join('');
  return name || c.id;
}

// The list entry's name becomes a text field: Enter (or leaving it) renames, Esc keeps the name.
function startRename(c = activeCurve()) {
  if (!c) return;
  if (state.activeId !== c.id) activate(c.id);
  const li = $('curve-list').querySelector(`li[data-id="${CSS.escape(c.id)}"]`);
  const span = li && li.querySelector('.name');
  if (!span) return;
  const input = document.createElement('input');
  input.type = 'text';
  input.className = 'rename';
  input.value = c.name || c.id;
  input.maxLength = 64;
  let done = false;
  const finish = (keep) => {
    if (done) return;
    done = true;
    const name = cleanName(input.value, c);
    if (keep && name !== c.name) {
      edit('rename curve', () => {
        c.name = name;
        pushSync(c);
      });
    }
    renderList();
  };
  input.addEventListener('keydown', (e) => {
    if (e.key === 'Enter') finish(true);
    else if (e.key === 'Escape') finish(false);
    e.stopPropagation();
  });
  input.addEventListener('blur', () => finish(true));
  input.addEventListener('click', (e) => e.stopPropagation());
  span.replaceWith(input);
  input.focus();
  input.select();
}

function mirrorPlane() {
  const which = $('mirror-plane').value;
  if (which !== 'typed') return axisPlane(state.info, which);
  const point = parseVector($('mirror-point').value), normal = parseVector($('mirror-normal').value);
  if (!point || !normal) return null;
  return { point, normal };
}

// POST /api/curves/{id}/mirror: the server reflects and draws the copy; it becomes a curve of
// the page like any other (one history step).
async function mirrorActive() {
  const c = activeCurve();
  if (!c) return status('select a curve to mirror', true);
  const plane = mirrorPlane();
  if (!plane) return status('mirror: type the plane as a point "x, y, z" and a normal "x, y, z"', true);
  try {
    await c.sync.idle();
    const r = await api('POST', `/api/curves/${encodeURIComponent(c.id)}/mirror`, { plane });
    edit('mirror curve', () => {
      const m = makeCurve({ ...r, created: true });
      state.curves.push(m);
      activate(m.id);
    });
    persist();
    status(`mirrored ${c.name} as ${r.name}`);
  } catch (e) {
    reportError(e, 'mirror');
  }
}

// ---------------------------------------------------------------------------------------------
// Clicks, drags and keys on the view

// Projects the pixel through `camera` (captured when the pointer event happened).
async function projectPixel(camera, x, y) {
  const r = await api('POST', '/api/project', { camera, pixels: [[x, y]] });
  return { hit: r.points[0].p, ray: r.rays[0], status: r.points[0].status };
}

// Where a click puts a vertex: on the snap target (snap.js) when there is one, else where the
// camera ray through the pixel meets the cloud; null when it misses.
async function vertexAt(camera, x, y, snap) {
  if (snap) return { hit: snap.point, ray: snap.ray || cameraRayThrough(viewer, snap.point) };
  const res = await projectPixel(camera, x, y);
  return res.hit ? res : null;
}

// Appends a vertex to the selected curve, or inserts it at index `at` (>= 0).
async function addVertex(camera, x, y, { snap = null, at = -1 } = {}) {
  let res;
  try {
    res = await vertexAt(camera, x, y, snap);
  } catch (e) {
    reportError(e, 'click');
    return;
  }
  if (!res) {
    status('that click missed the cloud', false, 2000);
    return;
  }
  const active = activeCurve();
  if (active && active.hidden) {
    status('the selected curve is hidden: show it (the eye in the list, H) or start a new one (N)', true);
    return;
  }
  edit(at >= 0 ? 'insert vertex' : 'add vertex', () => {
    const c = activeCurve() || newCurve();
    const i = at >= 0 && at <= c.vertices.length ? at : c.vertices.length;
    c.vertices.splice(i, 0, res.ray.p);
    c.directions.splice(i, 0, res.ray.n);
    c.hits.splice(i, 0, res.hit);
    state.selectedVertex = i;
    redrawCurve(c);
    renderList();
    pushSync(c);
  });
}

// Snap targets for a new vertex of the selected curve: the other curves' ends, feature lines.
function snapForAdd(e) {
  if (e.altKey) return null;
  return findSnap(viewer, state.curves.filter((c) => c.id !== state.activeId), e.offsetX, e.offsetY);
}

let drag = null;  // {curve, index, start: [x, y], moved}
const dragQueue = new LatestWins(async ({ curve, index, camera, x, y, snap }) => {
  let res;
  try {
    res = await vertexAt(camera, x, y, snap);
  } catch (e) {
    reportError(e, 'drag');
    return;
  }
  if (!res || curve.removed || index >= curve.vertices.length) return;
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
    const index = c && !c.hidden ? viewer.pickHandle(c.hits, e.offsetX, e.offsetY) : -1;
    if (index >= 0) {
      history.begin('move vertex');  // the whole drag is one step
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
    if (!drag) {
      if (e.buttons === 0) showSnapCue(viewer, snapForAdd(e)?.point || null);  // where a click would snap
      return;
    }
    if (Math.hypot(e.offsetX - drag.start[0], e.offsetY - drag.start[1]) > 3) drag.moved = true;
    if (!drag.moved) return;
    const dragged = drag.curve;
    const snap = e.altKey ? null : findSnap(viewer, state.curves, e.offsetX, e.offsetY, (c) => c === dragged);
    showSnapCue(viewer, snap ? snap.point : null);
    dragQueue.push({ curve: drag.curve, index: drag.index, camera: viewer.cameraJson(), x: e.offsetX, y: e.offsetY, snap });
  });
  const end = (e) => {
    if (drag) {
      drag = null;
      showSnapCue(viewer, null);
      dragQueue.idle().then(() => {
        history.commit();
        updateUndoButtons();
      });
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
      const snap = snapForAdd(e);
      const c = activeCurve();
      const at = e.shiftKey && c && !c.hidden ? insertionIndex(c, (p) => viewer.screenOf(p), x, y) : -1;
      clickChain = clickChain.then(() => addVertex(camera, x, y, { snap, at }));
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
  edit('delete vertex', () => {
    for (const a of [c.vertices, c.directions, c.hits]) a.splice(state.selectedVertex, 1);
    state.selectedVertex = Math.min(state.selectedVertex, c.vertices.length - 1);
    redrawCurve(c);
    renderList();
    pushSync(c);
  });
}

function deleteActiveCurve() {
  const c = activeCurve();
  if (c) edit('delete curve', () => deleteCurve(c));
}

// shortcuts.js reads the keys wherever the focus is (except text fields).
function installKeys() {
  installShortcuts({
    undo,
    redo,
    deleteVertex: deleteSelectedVertex,
    deleteCurve: deleteActiveCurve,
    newCurve: () => edit('new curve', () => newCurve()),
    toggleClosed: () => setClosed(activeCurve(), !(activeCurve() && activeCurve().closed)),
    toggleHidden: () => toggleHidden(),
    rename: () => startRename(),
    fit: () => viewer.fit(),
    escape: () => {
      state.selectedVertex = -1;
      const c = activeCurve();
      if (c) redrawCurve(c);
      renderList();
    },
  });
}

// ---------------------------------------------------------------------------------------------
// Panel controls

function installControls() {
  $('new-curve').addEventListener('click', () => edit('new curve', () => newCurve()));
  $('delete-curve').addEventListener('click', deleteActiveCurve);
  $('delete-vertex').addEventListener('click', deleteSelectedVertex);
  $('undo').addEventListener('click', undo);
  $('redo').addEventListener('click', redo);
  $('mode').addEventListener('change', () => {
    const c = activeCurve();
    if (!c) return;
    edit('mode', () => {
      c.mode = $('mode').value;
      pushSync(c);
    });
  });
  // One slider drag is one step: begun by its first input event, ended by its change event.
  $('gamma').addEventListener('input', () => {
    const g = Number($('gamma').value);
    $('gamma-value').textContent = g.toFixed(2);
    const c = activeCurve();
    if (!c) return;
    history.begin('gamma');
    c.gamma = g;
    pushSync(c);
    updateUndoButtons();
  });
  $('gamma').addEventListener('change', () => {
    history.commit();
    updateUndoButtons();
  });
  $('degree').addEventListener('change', () => {
    const c = activeCurve();
    if (!c) return;
    edit('degree', () => {
      c.degree = Number($('degree').value);
      pushSync(c);
    });
  });
  $('closed').addEventListener('change', () => setClosed(activeCurve(), $('closed').checked));
  // In the click chain, so that the copy joins the list in order (and idle() waits for it).
  $('mirror').addEventListener('click', () => (clickChain = clickChain.then(mirrorActive)));
  $('mirror-plane').addEventListener('change', () => ($('mirror-typed').hidden = $('mirror-plane').value !== 'typed'));
  $('units').addEventListener('change', () => {
    setDisplayUnit($('units').value);
    renderList();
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
    state.unsaved = false;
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
    state.unsaved = false;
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

// The cloud's unit (serve --units) first, then the others; the pick is kept per cloud.
function fillUnits(info) {
  const shown = initUnits(info);
  const sel = $('units');
  sel.length = 0;  // another cloud: its own unit first
  const own = cloudUnits();
  sel.add(new Option(own === 'units' ? 'units (unknown)' : `${own} (the cloud's)`, own));
  for (const u of UNIT_CHOICES) if (u !== own) sel.add(new Option(u, u));
  sel.value = shown;
}

// The cloud the server serves now: its info, points, colourings and curves (on start, and after
// another cloud was opened, here or in another tab).
async function loadCloud(info) {
  state.info = info;
  setCloudId(info.cloud_id);
  fillUnits(info);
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
  for (const o of Array.from(sel.options))  // height and clay stay; the cloud's own colourings go
    if (o.value === 'rgb' || o.value.startsWith('field:')) o.remove();
  if (info.colours) sel.add(new Option('scan colours', 'rgb'));
  for (const f of info.fields) sel.add(new Option(f, `field:${f}`));
  if (info.features && info.features.available && !info.fields.includes('curvature'))
    sel.add(new Option('curvature (after feature lines)', 'field:curvature'));
  status('', false);
  await restoreCurves();
  state.unsaved = state.curves.length > 0;  // not known to be in a file
  renderList();
}

// Before another cloud replaces this one: the curves go with the old cloud, so unsaved ones are
// saved first or discarded only when the designer says so.
async function beforeOpen() {
  await window.cloudcurves.idle();
  const drawn = state.curves.filter((c) => c.vertices.length > 0).length;
  if (!drawn || !state.unsaved) return true;
  const answer = await askDiscard(drawn, state.info.name);
  if (answer === 'save') await saveDesign();
  return answer !== 'cancel';
}

async function switchCloud(info) {
  state.info = null;  // no persist() now: this browser's copy of the old cloud's design stays
  adopt([]);
  features.reset();
  await loadCloud(info);
  await features.restore();
}

// Another tab may open another cloud: the page follows (its curves went with the old cloud).
function watchCloud() {
  setInterval(async () => {
    if (opener.busy || document.hidden) return;
    try {
      const info = await api('GET', '/api/info');
      if (info.cloud_id !== state.info.cloud_id) {
        status(`the server opened ${info.name}`, false, 6000);
        await switchCloud(info);
      }
    } catch (e) {
      // the server stopped: the next call says so
    }
  }, 3000);
}

async function main() {
  viewer = new Viewer($('canvas'));
  viewer.onLegend = showLegend;
  const layout = initLayout({ onResize: () => viewer.resize() });
  const info = await api('GET', '/api/info');
  fillDrawMenus(info);
  installPointer($('canvas'));
  installKeys();
  installControls();
  await loadCloud(info);
  features = await initFeatures({ viewer, status, reportError, onLines: featuresUpdated });
  opener = initCloudOpen({
    status,
    beforeOpen,
    onOpened: async () => switchCloud(await api('GET', '/api/info')),
  });
  watchCloud();
  updateUndoButtons();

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
  history,
  displayUnit,
  screenOf: (p) => viewer.screenOf(p),
  idle: async () => {
    await clickChain;
    await dragQueue.idle();
    await Promise.all(state.curves.map((c) => c.sync.idle()));
    await restoreChain;
    await Promise.all(state.curves.map((c) => c.sync.idle()));
    await Promise.all([...retired.values()].map((c) => c.sync.idle()));
  },
};

main().catch((e) => {
  reportError(e, 'start');
  status(`start: ${e.message}`, true, 0);  // stays: the page cannot go on
  document.body.dataset.ready = 'error';
});
