// The server redraws a curve incrementally while a vertex is dragged (one IncrementalDrawer per
// curve, docs/drawing.md "Redrawing after an edit"): in every mode, after a drag in the page the
// stored curve is exactly what a fresh curve of the same design draws. Speed itself is measured by
// bench/redraw_bench.cpp and bench/curve_update_bench.cpp, never asserted here.
//
// Usage: node test/e2e_speed.mjs PATH/TO/cloudcurves (test/harness.mjs: skips, screenshots)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import {
  session, call, get, shot, idle, nearest, frontPoint, canvasBox, clickWorld, startSession, stopSession,
} from './harness.mjs';

let page, info, id;

before(async () => {
  await startSession();
  ({ page, info } = session);
});

after(stopSession);

// What an answer says about the drawing (not which curve, which revision or how long it took).
function drawing(c) {
  const { id: _id, name: _n, revision: _r, seconds: _s, ...rest } = c;  // the name is by default the id
  return rest;
}

async function dragHandle(index, dy, steps = 8) {
  const c = await get(`/api/curves/${id}`);
  const s = await page.evaluate((w) => window.cloudcurves.screenOf(w), c.handles[index]);
  const box = await canvasBox();
  await page.mouse.move(box.x + s[0], box.y + s[1]);
  await page.mouse.down();
  for (let i = 1; i <= steps; ++i) await page.mouse.move(box.x + s[0], box.y + s[1] + dy * i / steps);
  await page.mouse.up();
  await idle();
  return c;
}

test('a curve of eight clicks', async () => {
  for (let i = 0; i < 8; ++i) await clickWorld(page, frontPoint(-90 + 25 * i, 30 + 8 * Math.sin(i)));
  const { curves } = await get('/api/curves');
  assert.equal(curves.length, 1);
  id = curves[0].id;
  assert.equal(curves[0].vertices.length, 8);
  assert.equal(curves[0].status, 'complete');
});

const modes = ['smooth-spline', 'spline', 'smooth', 'subdivide', 'explicit'];
for (const [k, mode] of modes.entries()) {
  test(`${mode}: after a drag the curve is what a fresh draw of its design gives`, async () => {
    await page.locator('#mode').selectOption(mode);
    await idle();
    const before = await dragHandle(3, k % 2 ? -25 : 25);  // down and up in turn: stays on the last
    const dragged = await get(`/api/curves/${id}`);
    assert.equal(dragged.mode, mode);
    assert.ok(dragged.revision > before.revision);
    const moved = Math.hypot(...dragged.handles[3].map((v, k) => v - before.handles[3][k]));
    assert.ok(moved > 3 * info.spacing, `the vertex moved only ${moved}`);
    assert.deepEqual(dragged.handles[0], before.handles[0], 'an unmoved vertex moved');
    assert.ok(nearest(dragged.points[Math.floor(dragged.points.length / 2)]) < 4 * info.spacing);
    // The same design drawn from nothing, as another curve.
    const { vertices, directions, gamma, degree, method } = dragged;
    const res = await call('api/curves', {
      method: 'POST', headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify({ vertices, directions, mode, gamma, degree, method }),
    });
    assert.equal(res.status, 201);
    const fresh = await res.json();
    assert.deepEqual(drawing(dragged), drawing(fresh));
    assert.equal((await call(`api/curves/${fresh.id}`, { method: 'DELETE' })).status, 200);
    // The page shows the stored curve.
    const shown = await page.evaluate(() => {
      const c = window.cloudcurves.activeCurve();
      return { revision: c.revision, n: c.points.length };
    });
    assert.equal(shown.revision, dragged.revision);
    assert.equal(shown.n, dragged.points.length);
    await shot(`speed-${mode}.png`);
  });
}
