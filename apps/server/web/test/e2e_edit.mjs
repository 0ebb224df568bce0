// Browser tests of curve editing (docs/web.md): keys wherever the focus is, undo/redo of every
// edit with the server's curve list following, inserting a vertex, closed curves, rename and hide,
// mirror, snapping to another curve's end, lengths with their unit, the `?` help.
//
// Usage: node test/e2e_edit.mjs PATH/TO/cloudcurves (test/harness.mjs: skips, screenshots)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import {
  session, call, get, shot, idle, nearest, frontPoint, canvasBox, clickWorld, openPage, startSession, stopSession,
} from './harness.mjs';

let page, info;

before(async () => {
  await startSession({ serve: ['--units', 'mm'] });
  ({ page, info } = session);
  if (process.env.E2E_LOG) page.on('request', (r) => r.url().includes('/api/curves') || r.url().includes('/api/design') ? console.log('  ', r.method(), r.url().replace(/.*\/api/, '/api'), (r.postData() || '').slice(0, 60)) : null);
  page.on('console', (m) => { if (m.type() === 'warning' || m.type() === 'error') console.log('page:', m.text()); });
});

after(stopSession);

// Where two curve lists differ first: "curve 1 (curve2) points", for the messages.
function firstDifference(a, b) {
  if (a.length !== b.length) return `${a.length} curves, expected ${b.length}`;
  for (let i = 0; i < a.length; ++i)
    for (const k of new Set([...Object.keys(a[i]), ...Object.keys(b[i])]))
      if (JSON.stringify(a[i][k]) !== JSON.stringify(b[i][k])) return `curve ${i} (${a[i].id}/${b[i].id}) ${k}`;
  return 'none';
}

async function expectCurves(expected, what) {
  const actual = await serverCurves();
  assert.ok(JSON.stringify(actual) === JSON.stringify(expected),
    `${what}: differs at ${firstDifference(actual, expected)} (ids ${actual.map((c) => c.id)}, expected ${expected.map((c) => c.id)})`);
}

// The server's curves without what changes on every redraw (revision, timing).
async function serverCurves() {
  const { curves } = await get('/api/curves');
  return curves.map(({ revision, seconds, ...c }) => c);
}

async function screenOf(world) {
  return page.evaluate((w) => window.cloudcurves.screenOf(w), world);
}

async function clickAt(s, modifiers = []) {
  const box = await canvasBox();
  for (const m of modifiers) await page.keyboard.down(m);
  await page.mouse.click(box.x + s[0], box.y + s[1]);
  for (const m of modifiers) await page.keyboard.up(m);
  await idle();
}

// Drags vertex `index` of the selected curve by (dx, dy) pixels in steps.
async function dragVertex(index, dx, dy) {
  const hit = await page.evaluate((i) => window.cloudcurves.activeCurve().hits[i], index);
  const s = await screenOf(hit);
  const box = await canvasBox();
  await page.mouse.move(box.x + s[0], box.y + s[1]);
  await page.mouse.down();
  for (let k = 1; k <= 8; ++k) await page.mouse.move(box.x + s[0] + dx * k / 8, box.y + s[1] + dy * k / 8);
  await page.mouse.up();
  await idle();
}

const active = () => page.evaluate(() => {
  const c = window.cloudcurves.activeCurve();
  return c && { id: c.id, n: c.vertices.length, name: c.name };
});

test('keys work after a slider and a menu were used: N starts a second curve', async () => {
  for (const x of [-60, 0]) await clickWorld(page, frontPoint(x, 30));
  // The slider and the menu keep the focus after use; the keys must still reach the page.
  await page.locator('#gamma').focus();
  await page.keyboard.press('ArrowRight');
  await page.locator('#degree').selectOption('2');
  await page.locator('#degree').focus();
  await idle();
  assert.equal(await page.evaluate(() => document.activeElement.id), 'degree');
  await page.keyboard.press('n');
  assert.equal(await page.locator('#degree').inputValue(), '2', 'N went to the menu (type-ahead)');
  for (const x of [20, 70]) await clickWorld(page, frontPoint(x, 45));
  const curves = await serverCurves();
  assert.equal(curves.length, 2, 'N did not start a second curve');
  assert.equal(curves[0].vertices.length, 2);
  assert.equal(curves[1].vertices.length, 2, 'the clicks went into the first curve');
  // Delete after the slider: the selected (last) vertex of the second curve goes.
  await page.locator('#gamma').focus();
  await page.keyboard.press('Delete');
  await idle();
  assert.equal((await serverCurves())[1].vertices.length, 1, 'Delete did nothing with the focus on the slider');
  await page.keyboard.press('Control+z');
  await idle();
  assert.equal((await serverCurves())[1].vertices.length, 2, 'Ctrl+Z with the focus on the slider');
  // Text fields keep their keys: N typed in the typed-plane field is text.
  await page.locator('#mirror-plane').selectOption('typed');
  await page.locator('#mirror-point').fill('');
  await page.locator('#mirror-point').press('n');
  assert.equal(await page.locator('#mirror-point').inputValue(), 'n');
  assert.equal((await serverCurves()).length, 2, 'N in a text field started a curve');
  await page.locator('#mirror-point').fill('');
  await page.locator('#mirror-plane').selectOption('y');
  await page.locator('#canvas').focus();
  await shot('edit-01-two-curves.png');
});

test('Ctrl+Z undoes every edit and Ctrl+Shift+Z / Ctrl+Y redo it, GET /api/curves following', async () => {
  const depth = () => page.evaluate(() => window.cloudcurves.history.undoStack.length);
  const startDepth = await depth();  // test 1's edits are in the history too
  const states = [await serverCurves()];
  const labels = [];
  const step = async (label, fn) => {
    await fn();
    await idle();
    states.push(await serverCurves());
    labels.push(label);
    assert.notDeepEqual(states.at(-1), states.at(-2), `${label} changed nothing on the server`);
  };
  const selectCurve = async (i) => {
    await page.locator('#curve-list li').nth(i).click();
    await idle();
  };
  await selectCurve(0);
  await step('add vertex', () => clickWorld(page, frontPoint(50, 35)));
  await step('move vertex', () => dragVertex(1, 25, -15));
  await step('insert vertex', async () => {
    // On the drawn curve halfway between its first two vertices' nodes.
    const c = await page.evaluate(() => window.cloudcurves.activeCurve());
    const mid = c.points[Math.floor(c.points.length / 4)];
    await clickAt(await screenOf(mid), ['Shift']);
  });
  await step('delete vertex', async () => {
    await page.evaluate(() => { window.cloudcurves.state.selectedVertex = 0; });
    await page.keyboard.press('Delete');
  });
  await step('mode', () => page.locator('#mode').selectOption('explicit'));
  await step('mode smooth', () => page.locator('#mode').selectOption('smooth'));
  const before = await page.evaluate(() => window.cloudcurves.history.undoStack.length);
  await step('gamma (one slider drag)', async () => {
    const box = await page.locator('#gamma').boundingBox();
    const y = box.y + box.height / 2;
    await page.mouse.move(box.x + 6, y);
    await page.mouse.down();
    for (let i = 1; i <= 10; ++i) await page.mouse.move(box.x + 6 + (box.width - 12) * i / 10, y);
    await page.mouse.up();
  });
  assert.equal(await page.evaluate(() => window.cloudcurves.history.undoStack.length), before + 1,
    'a slider drag is one step');
  await step('degree', () => page.locator('#degree').selectOption('3'));
  await step('closed', () => page.locator('#closed').check());
  await step('rename', async () => {
    await page.keyboard.press('F2');
    await page.keyboard.press('Control+a');
    await page.keyboard.type('Vamp line');
    await page.keyboard.press('Enter');
  });
  await step('hide', () => page.keyboard.press('h'));
  await step('show', () => page.keyboard.press('h'));
  await step('mirror', () => page.locator('#mirror').click());
  await step('new curve', () => page.keyboard.press('n'));
  await step('delete curve (the first, not the last)', async () => {
    await selectCurve(0);
    await page.keyboard.press('Shift+Delete');
  });
  await shot('edit-02-after-edits.png');
  if (process.env.E2E_LOG) console.log('--- undo');
  const n = states.length - 1;
  for (let i = n; i > 0; --i) {
    await page.keyboard.press('Control+z');
    await idle();
    await expectCurves(states[i - 1], `Ctrl+Z of "${labels[i - 1]}"`);
  }
  assert.equal(await depth(), startDepth, 'each edit was one step');
  for (let i = 1; i <= n; ++i) {
    await page.keyboard.press(i % 2 ? 'Control+Shift+z' : 'Control+y');
    await idle();
    await expectCurves(states[i], `redo of "${labels[i - 1]}"`);
  }
  // The buttons do the same.
  await page.locator('#undo').click();
  await idle();
  assert.deepEqual(await serverCurves(), states[n - 1]);
  await page.locator('#redo').click();
  await idle();
  assert.deepEqual(await serverCurves(), states[n]);
});

test('Shift+click on the curve inserts a vertex between its neighbours; a click elsewhere appends', async () => {
  await page.keyboard.press('n');
  for (const x of [-80, -20, 40]) await clickWorld(page, frontPoint(x, 20));
  let c = (await serverCurves()).at(-1);
  assert.equal(c.vertices.length, 3);
  // A spot of the drawn curve between the first two handles.
  const near = (p, q) => Math.hypot(...p.map((v, k) => v - q[k]));
  const nearestNode = (h) => c.points.reduce((best, p, k) => (near(p, h) < near(c.points[best], h) ? k : best), 0);
  const k0 = nearestNode(c.handles[0]), k1 = nearestNode(c.handles[1]);
  const spot = c.points[Math.round((k0 + k1) / 2)];
  await clickAt(await screenOf(spot), ['Shift']);
  c = (await serverCurves()).at(-1);
  assert.equal(c.vertices.length, 4);
  // Where the click's ray met the cloud: under the pointer (the drawn spot itself may float a
  // little off the cloud along its ray, gamma > 0).
  const [sx, sy] = await screenOf(spot), [hx, hy] = await screenOf(c.handles[1]);
  assert.ok(Math.hypot(hx - sx, hy - sy) < 2, `inserted at pixel ${hx}, ${hy}, clicked ${sx}, ${sy}`);
  assert.ok(near(c.handles[2], c.handles[3]) > 0 && c.handles[0][0] < c.handles[1][0] && c.handles[1][0] < c.handles[2][0],
    'the new vertex lies between its neighbours');
  // A click off the curve appends.
  await clickWorld(page, frontPoint(90, 20));
  c = (await serverCurves()).at(-1);
  assert.equal(c.vertices.length, 5);
  assert.ok(c.handles[4][0] > 80);
  await shot('edit-03-inserted.png');
});

test('a closed curve returns to its first vertex; C toggles it', async () => {
  await page.keyboard.press('c');
  await idle();
  let c = (await serverCurves()).at(-1);
  assert.equal(c.closed, true);
  assert.equal(c.status, 'complete', c.message);
  assert.deepEqual(c.points[0], c.points.at(-1));
  assert.ok(await page.locator('#closed').isChecked());
  assert.match(await page.locator('#curve-stats').textContent(), /closed/);
  await shot('edit-04-closed.png');
  await page.locator('#closed').uncheck();
  await idle();
  c = (await serverCurves()).at(-1);
  assert.equal(c.closed, false);
  assert.notDeepEqual(c.points[0], c.points.at(-1));
});

test('a curve started at another\'s end shares that end point exactly; Alt disables snapping', async () => {
  const target = (await serverCurves()).at(-1);
  const end = target.handles.at(-1);
  const s = await screenOf(end);
  await page.keyboard.press('n');
  const box = await canvasBox();
  await page.mouse.move(box.x + s[0] + 5, box.y + s[1] - 4);
  assert.equal(await page.evaluate(() => document.body.dataset.snap), 'on', 'no snap cue near the end');
  await shot('edit-05-snap-cue.png');
  await clickAt([s[0] + 5, s[1] - 4]);
  await clickWorld(page, frontPoint(60, 60));
  const c = (await serverCurves()).at(-1);
  assert.equal(c.vertices.length, 2);
  assert.deepEqual(c.handles[0], end, 'the snapped vertex is not exactly the other curve\'s end');
  assert.deepEqual(c.vertices[0], target.vertices.at(-1));
  const gap = Math.hypot(...c.points[0].map((v, k) => v - target.points.at(-1)[k]));
  assert.ok(gap < 1e-6 * info.spacing, `the drawn curves meet ${gap} apart`);
  // With Alt held the click lands where it is: near the end but not on it.
  await page.keyboard.press('n');
  await clickAt([s[0] + 6, s[1] - 5], ['Alt']);
  const d = (await serverCurves()).at(-1);
  assert.equal(d.vertices.length, 1);
  assert.notDeepEqual(d.handles[0], end, 'Alt did not disable snapping');
  await page.keyboard.press('Shift+Delete');
  await idle();
});

test('a dragged vertex snaps to another curve\'s end; a new one to a feature line point', async () => {
  // A feature line through two cloud points, shown as a finished feature job shows its lines.
  const a = frontPoint(-40, 60), b = frontPoint(-25, 60);
  await page.evaluate(([p, q]) => window.cloudcurves.viewer.setFeatureLines([{ kind: 'ridge', points: [p, q] }]), [a, b]);
  await page.keyboard.press('n');
  const s = await screenOf(a);
  await clickAt([s[0] + 4, s[1] + 3]);
  let c = (await serverCurves()).at(-1);
  assert.equal(c.vertices.length, 1);
  // The vertex's ray is the camera's ray through the feature point: it passes through it.
  const p = c.vertices[0], n = c.directions[0], d = a.map((v, k) => v - p[k]);
  const along = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
  const off = Math.hypot(...d.map((v, k) => v - along * n[k]));
  assert.ok(off < 1e-9 * Math.hypot(...d), `the ray passes ${off} from the feature point`);
  assert.ok(Math.hypot(...c.handles[0].map((v, k) => v - a[k])) < 2 * info.spacing, 'the vertex is not at the feature point');
  // A second vertex, then dragged onto the first curve's first vertex: it takes that vertex's ray.
  await clickWorld(page, frontPoint(-10, 75));
  const target = (await serverCurves())[0];
  const t = await screenOf(target.handles[0]);
  const from = await screenOf((await serverCurves()).at(-1).handles[1]);
  const box = await canvasBox();
  await page.mouse.move(box.x + from[0], box.y + from[1]);
  await page.mouse.down();
  for (let k = 1; k <= 8; ++k)
    await page.mouse.move(box.x + from[0] + (t[0] + 3 - from[0]) * k / 8, box.y + from[1] + (t[1] - 2 - from[1]) * k / 8);
  assert.equal(await page.evaluate(() => document.body.dataset.snap), 'on', 'no snap cue while dragging near the end');
  await page.mouse.up();
  await idle();
  c = (await serverCurves()).at(-1);
  assert.deepEqual(c.vertices[1], target.vertices[0]);
  assert.deepEqual(c.handles[1], target.handles[0]);
  await page.evaluate(() => window.cloudcurves.viewer.setFeatureLines(null));
  await page.keyboard.press('Shift+Delete');
  await idle();
});

test('rename and hide: kept by the server and through a reload; hidden curves are not drawn but exported', async () => {
  const id = (await active()).id;
  const row = page.locator(`#curve-list li[data-id="${id}"]`);
  await row.locator('.name').dblclick();
  await page.keyboard.press('Control+a');
  await page.keyboard.type('Quarter line');
  await page.keyboard.press('Enter');
  await idle();
  let c = (await serverCurves()).find((x) => x.id === id);
  assert.equal(c.name, 'Quarter line');
  await row.locator('.eye').click();
  await idle();
  c = (await serverCurves()).find((x) => x.id === id);
  assert.equal(c.hidden, true);
  assert.equal(await page.evaluate((i) => window.cloudcurves.viewer.curveObjects.has(i), id), false, 'a hidden curve is drawn');
  const exported = await (await call('api/export?format=json')).json();
  assert.ok(exported.curves.some((x) => x.id === id), 'a hidden curve is not exported');
  await shot('edit-06-hidden.png');
  await page.reload();
  await page.waitForFunction(() => document.body.dataset.ready === 'true');
  const shown = await page.evaluate((i) => {
    const x = window.cloudcurves.state.curves.find((k) => k.id === i);
    return { name: x.name, hidden: x.hidden, drawn: window.cloudcurves.viewer.curveObjects.has(i) };
  }, id);
  assert.deepEqual(shown, { name: 'Quarter line', hidden: true, drawn: false });
  assert.match(await page.locator(`#curve-list li[data-id="${id}"] .name`).textContent(), /Quarter line/);
  await page.locator(`#curve-list li[data-id="${id}"] .eye`).click();
  await idle();
  assert.equal((await serverCurves()).find((x) => x.id === id).hidden, false);
});

test('mirror across a typed plane: reflected vertices, drawn onto the cloud, named "(mirrored)"', async () => {
  const id = (await active()).id;
  await page.locator('#gamma').fill('0');  // every node at its projection: on the cloud
  await idle();
  const original = (await serverCurves()).find((x) => x.id === id);
  assert.equal(original.gamma, 0);
  // The plane x = 0 (the last's cross-section midway, so the copy lands on the cloud too).
  await page.locator('#mirror-plane').selectOption('typed');
  await page.locator('#mirror-point').fill('0, 0, 0');
  await page.locator('#mirror-normal').fill('1, 0, 0');
  await page.locator('#mirror').click();
  await idle();
  const curves = await serverCurves();
  const m = curves.at(-1);
  assert.equal(m.name, `${original.name} (mirrored)`);
  assert.equal(m.mode, original.mode);
  original.vertices.forEach((v, i) => {
    assert.ok(Math.abs(m.vertices[i][0] + v[0]) < 1e-9 && m.vertices[i][1] === v[1] && m.vertices[i][2] === v[2], `vertex ${i}`);
  });
  assert.notEqual(m.status, 'failed', m.message);
  const worst = Math.max(...m.points.map(nearest));
  assert.ok(worst < 4 * info.spacing, `a mirrored curve point lies ${worst} from the cloud`);
  assert.equal((await active()).id, m.id, 'the copy is selected');
  await shot('edit-07-mirrored.png');
  // A bad typed plane is refused on the page.
  await page.locator('#mirror-normal').fill('0, 0');
  await page.locator('#mirror').click();
  assert.match(await page.locator('#status').textContent(), /mirror/);
  const bad = await call(`api/curves/${m.id}/mirror`, {
    method: 'POST', headers: { 'Content-Type': 'application/json' },
    body: JSON.stringify({ plane: { point: [0, 0, 0], normal: [0, 0, 0] } }),
  });
  assert.equal(bad.status, 400);
  assert.equal((await bad.json()).path, '/plane/normal');
  await page.locator('#mirror-plane').selectOption('y');
});

test('lengths carry their unit, and the unit picked is kept for this cloud', async () => {
  assert.equal(info.units, 'mm');
  const c = (await serverCurves()).at(-1);
  const meta = await page.locator(`#curve-list li[data-id="${c.id}"] .meta`).textContent();
  assert.match(meta, / mm( · \w+)?$/, meta);
  const shownMm = Number(meta.match(/([\d.]+) mm/)[1]);
  assert.ok(Math.abs(shownMm - c.length) <= 0.001 * c.length + 0.05, `${shownMm} vs ${c.length}`);
  assert.match(await page.locator('#curve-stats').textContent(), /length [\d.]+ mm/);
  await page.locator('#units').selectOption('cm');
  const cm = await page.locator(`#curve-list li[data-id="${c.id}"] .meta`).textContent();
  const shownCm = Number(cm.match(/([\d.]+) cm/)[1]);
  assert.ok(Math.abs(shownCm * 10 - c.length) <= 0.001 * c.length + 0.5, `${shownCm} cm vs ${c.length} mm`);
  await page.reload();
  await page.waitForFunction(() => document.body.dataset.ready === 'true');
  assert.equal(await page.locator('#units').inputValue(), 'cm');
  assert.match(await page.locator(`#curve-list li[data-id="${c.id}"] .meta`).textContent(), / cm( · \w+)?$/);
  await page.locator('#units').selectOption('mm');
  await shot('edit-08-units.png');
});

test('? shows every shortcut, Esc closes it', async () => {
  await page.locator('#gamma').focus();
  await page.keyboard.press('?');
  assert.equal(await page.locator('#help').isVisible(), true);
  const rows = await page.locator('#help-keys tr').count();
  assert.ok(rows >= 12, `${rows} shortcuts listed`);
  const text = await page.locator('#help').textContent();
  for (const k of ['Ctrl+Z', 'Ctrl+Y', 'Delete', 'N', 'Shift+click', 'Alt', 'F2', 'Esc']) assert.ok(text.includes(k), k);
  await shot('edit-09-help.png');
  const count = (await serverCurves()).length;
  await page.keyboard.press('n');  // keys other than Esc and ? do nothing while it is shown
  assert.equal((await serverCurves()).length, count);
  await page.keyboard.press('Escape');
  assert.equal(await page.locator('#help').isVisible(), false);
});
