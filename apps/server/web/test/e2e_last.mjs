// End-to-end test of the sample last's style lines in the page: `cloudcurves sample last --design`
// writes the designer's lines (topline, vamp, quarter lines, featherline), the server draws them
// onto the 200k-point last (PUT /api/design, as Load design does), and a page opened afterwards
// shows all five, complete and on the cloud.
//
// Usage: node test/e2e_last.mjs PATH/TO/cloudcurves (test/harness.mjs: skips, screenshots)
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { session, call, get, shot, nearest, openPage, startSession, stopSession } from './harness.mjs';

const designDir = mkdtempSync(join(tmpdir(), 'cloudcurves-last-'));
const designFile = join(designDir, 'style_lines.json');
const names = ['topline', 'vamp', 'quarter_lateral', 'quarter_medial', 'featherline'];

before(async () => {
  await startSession({ sample: ['last', '-n', '200000', '--design', designFile], openFirstPage: false });
});

after(async () => {
  await stopSession();
  rmSync(designDir, { recursive: true, force: true });
});

test('the last\'s style lines load, lie on the cloud and show in the page', async () => {
  const design = JSON.parse(readFileSync(designFile, 'utf8'));
  assert.deepEqual(design.polylines.map((p) => p.id), names);
  const res = await call('api/design',
    { method: 'PUT', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(design) });
  assert.equal(res.status, 200, await res.clone().text());
  const { curves } = await get('/api/curves');
  assert.equal(curves.length, names.length);
  const { spacing } = session.info;
  for (const c of curves) {
    assert.equal(c.status, 'complete', `${c.name || c.id}: ${c.message || ''}`);
    const d = c.points.map(nearest);
    const worst = Math.max(...d);
    const at = c.points[d.indexOf(worst)].map((v) => v.toFixed(1)).join(', ');
    console.log(`${c.name || c.id}: ${c.points.length} points, ${c.mode}, gamma ${c.gamma}; farthest ${worst.toFixed(3)} from the cloud at (${at})`);
    // Random samples leave holes: a point of the surface is ~1-3 spacings from the nearest sample
    // (tests/shoe_last_test.cpp measures the distance to the exact surface: within a spacing).
    assert.ok(worst < 4 * spacing, `a curve point lies ${worst} from the cloud (spacing ${spacing})`);
  }
  // The closed lines end where they start.
  for (const i of [0, 4]) {
    const p = curves[i].points;
    const gap = Math.hypot(...p[0].map((v, k) => v - p[p.length - 1][k]));
    assert.ok(gap < spacing, `${names[i]} is not closed: ${gap}`);
  }
  const page = await openPage();
  const shown = await page.evaluate(() => window.cloudcurves.state.curves.length);
  assert.equal(shown, names.length);
  await shot('last-style-lines.png', page);
  await page.close();
});
