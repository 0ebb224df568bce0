// End-to-end test of the first thing a newcomer sees: `cloudcurves serve` without a CLOUD serves
// the built-in sample last (200,000 points, mm) with its designer's style lines (topline, vamp,
// quarter lines, featherline), and the page opens on them: all five drawn, complete, on the cloud.
//
// Usage: node test/e2e_first_load.mjs PATH/TO/cloudcurves (test/harness.mjs: skips, screenshots)
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { session, get, shot, nearest, startSession, stopSession } from './harness.mjs';

const names = ['topline', 'vamp', 'quarter_lateral', 'quarter_medial', 'featherline'];

before(async () => {
  await startSession({ sample: null, viewport: { width: 1280, height: 800 } });
});

after(stopSession);

test('serve without a cloud: the sample last, in mm, with its five style lines in the page', async () => {
  const { info } = session;
  assert.equal(info.name, 'sample last');
  assert.equal(info.points, 200000);
  assert.equal(info.units, 'mm');
  const { curves } = await get('/api/curves');
  assert.deepEqual(curves.map((c) => c.id), names);
  for (const c of curves) {
    assert.equal(c.status, 'complete', `${c.id}: ${c.message || ''}`);
    assert.equal(c.mode, 'smooth-spline');
    const worst = Math.max(...c.points.map(nearest));
    // Random samples leave holes: a point of the surface is ~1-3 spacings from the nearest sample.
    assert.ok(worst < 4 * info.spacing, `${c.id}: a point lies ${worst} from the cloud (spacing ${info.spacing})`);
  }
  const page = session.page;
  const shown = await page.evaluate(() => window.cloudcurves.state.curves.map((c) => c.id));
  assert.deepEqual(shown, names);
  assert.match(await page.locator('#curve-list').textContent(), /mm/, 'lengths without their unit');
  await shot('first-load.png');
});
