// End-to-end tests of `cloudcurves serve` in headless Chromium (Debian's /usr/bin/chromium) driven
// by Playwright (npm playwright-core): the page on the sample last, three clicks draw a curve that
// lies on the cloud, the gamma slider makes it shorter and smoother, a vertex drag, several
// curves, two tabs, export files, reload and localStorage restore, the feature panel; the API and
// the page without the run's token.
//
// Usage: node test/e2e.mjs PATH/TO/cloudcurves (test/harness.mjs: skips, screenshots)
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import {
  session, call, get, shot, idle, nearest, length, turning, frontPoint, canvasBox, clickWorld, openPage,
  waitReady, startSession, stopSession,
} from './harness.mjs';

let page, cloud, info, context, url;

before(async () => {
  await startSession();
  ({ page, cloud, info, context, url } = session);
});

after(stopSession);

test('the page shows the whole cloud', async () => {
  const shown = await page.evaluate(() => window.cloudcurves.state.shownPoints);
  assert.equal(shown, info.points);
  assert.equal(cloud.length / 3, info.points);
  const frames = await page.evaluate(() => window.cloudcurves.viewer.frames);
  assert.ok(frames >= 1, 'nothing rendered');
  await shot('01-loaded.png');
});

let first;  // the first curve's id

test('three clicks on the cloud draw a curve that lies on it', async () => {
  await page.locator('#gamma').fill('0');  // plain projections first: every node on the cloud
  for (const x of [-70, 10, 90]) await clickWorld(page, frontPoint(x, 25 - x / 5));  // down the side, heel to toe
  const { curves } = await get('/api/curves');
  assert.equal(curves.length, 1);
  const c = curves[0];
  first = c.id;
  assert.equal(c.vertices.length, 3);
  assert.equal(c.mode, 'smooth-spline');
  assert.equal(c.gamma, 0);
  assert.equal(c.status, 'complete', c.message);
  assert.ok(c.points.length >= 20, `${c.points.length} points`);
  const worst = Math.max(...c.points.map(nearest));
  console.log(`gamma 0: farthest curve point ${worst.toFixed(3)} from the nearest cloud point (spacing ${info.spacing.toFixed(3)})`);
  // Random samples leave holes: a point of the surface is ~1-3 spacings from the nearest sample.
  assert.ok(worst < 4 * info.spacing, `a curve point lies ${worst} from the cloud (spacing ${info.spacing})`);
  for (const h of c.handles) assert.ok(nearest(h) < 4 * info.spacing, 'a vertex handle is off the cloud');
  await shot('02-three-clicks.png');
});

test('moving the gamma slider makes the curve shorter and smoother', async () => {
  const before = (await get(`/api/curves/${first}`));
  const box = await page.locator('#gamma').boundingBox();
  const y = box.y + box.height / 2;
  await page.mouse.move(box.x + 6, y);  // the thumb at 0
  await page.mouse.down();
  for (let i = 1; i <= 20; ++i) await page.mouse.move(box.x + 6 + (box.width - 12) * i / 20, y);
  await page.mouse.up();
  await idle();
  const after = await get(`/api/curves/${first}`);
  assert.ok(after.gamma > 0.95, `gamma ${after.gamma}`);
  assert.ok(after.revision > before.revision);
  assert.equal(after.points.length, before.points.length, 'same nodes, moved along their rays');
  const l0 = length(before.points), l1 = length(after.points);
  const t0 = turning(before.points), t1 = turning(after.points);
  console.log(`gamma 0 -> ${after.gamma}: length ${l0.toFixed(2)} -> ${l1.toFixed(2)}, turning ${t0.toFixed(3)} -> ${t1.toFixed(3)} rad`);
  assert.ok(l1 < l0, 'not shorter');
  assert.ok(t1 < 0.8 * t0, 'not smoother');
  // The page shows what the server has: no stale response was drawn last.
  const shown = await page.evaluate(() => {
    const c = window.cloudcurves.activeCurve();
    return { revision: c.revision, gamma: c.gamma, n: c.points.length };
  });
  assert.equal(shown.revision, after.revision);
  assert.equal(shown.gamma, after.gamma);
  await shot('03-gamma-1.png');
});

test('dragging a vertex moves it on the cloud and redraws the curve', async () => {
  const before = await get(`/api/curves/${first}`);
  const s = await page.evaluate((w) => window.cloudcurves.screenOf(w), before.handles[1]);
  const box = await canvasBox();
  await page.mouse.move(box.x + s[0], box.y + s[1]);
  await page.mouse.down();
  for (let i = 1; i <= 10; ++i) await page.mouse.move(box.x + s[0], box.y + s[1] + 5 * i);
  await page.mouse.up();
  await idle();
  const after = await get(`/api/curves/${first}`);
  assert.equal(after.vertices.length, 3);
  assert.ok(after.handles[1], 'the moved vertex missed the cloud');
  const moved = Math.hypot(...after.handles[1].map((v, k) => v - before.handles[1][k]));
  assert.ok(moved > 5 * info.spacing, `vertex moved only ${moved}`);
  assert.ok(nearest(after.handles[1]) < 4 * info.spacing);
  assert.deepEqual(after.handles[0], before.handles[0]);
  assert.equal(after.status, 'complete');
  await shot('04-dragged.png');
});

test('several curves: a second one, a vertex deleted, the curve deleted', async () => {
  await page.locator('#new-curve').click();
  await page.locator('#mode').selectOption('explicit');
  for (const x of [-40, 40]) await clickWorld(page, frontPoint(x, 5));
  let { curves } = await get('/api/curves');
  assert.equal(curves.length, 2);
  const second = curves.find((c) => c.id !== first);
  assert.equal(second.mode, 'explicit');
  assert.equal(second.vertices.length, 2);
  assert.equal(second.status, 'complete');
  await clickWorld(page, frontPoint(100, 5));
  assert.equal((await get(`/api/curves/${second.id}`)).vertices.length, 3);
  await page.keyboard.press('Delete');  // the last vertex added is the selected one
  await idle();
  assert.equal((await get(`/api/curves/${second.id}`)).vertices.length, 2);
  await shot('05-two-curves.png');
  await page.locator('#delete-curve').click();
  await idle();
  ({ curves } = await get('/api/curves'));
  assert.deepEqual(curves.map((c) => c.id), [first]);
});

test('a second tab sees the same curves and can edit them', async () => {
  const tab = await openPage();
  const n = await tab.evaluate(() => window.cloudcurves.state.curves.length);
  assert.equal(n, 1);
  await tab.locator('#gamma').fill('0.4');
  await idle(tab);
  assert.equal((await get(`/api/curves/${first}`)).gamma, 0.4);
  await tab.close();
});

async function download(format) {
  const [dl] = await Promise.all([page.waitForEvent('download'), page.locator(`button.export[data-format=${format}]`).click()]);
  const file = join(session.scratch, `export.${format}`);
  await dl.saveAs(file);
  assert.equal(dl.suggestedFilename(), `curves.${format}`);
  return readFileSync(file, 'utf8');
}

test('export buttons download OBJ, JSON, SVG and DXF files of the curves', async () => {
  const c = await get(`/api/curves/${first}`);
  const obj = await download('obj');
  const v = obj.split('\n').filter((l) => l.startsWith('v '));
  const l = obj.split('\n').filter((l) => l.startsWith('l '));
  assert.equal(v.length, c.points.length);
  assert.equal(l.length, 1);
  const first3 = v[0].split(/\s+/).slice(1, 4).map(Number);
  assert.ok(Math.hypot(...first3.map((x, k) => x - c.points[0][k])) < 1e-3);
  const json = JSON.parse(await download('json'));
  assert.equal(json.curves.length, 1);
  assert.equal(json.curves[0].id, first);
  assert.equal(json.curves[0].points.length, c.points.length);
  assert.ok(json.curves[0].spline.control_points.length >= 3);
  assert.match(await download('svg'), /<polyline [^>]*points="[-\d., ]+"/);
  const dxf = await download('dxf');
  assert.match(dxf, /POLYLINE/);
  assert.equal((dxf.match(/\nVERTEX\n/g) || []).length, c.points.length);
});

test('reload keeps the design; after a server-side loss it comes back from localStorage', async () => {
  const c = await get(`/api/curves/${first}`);
  await page.reload();
  await waitReady(page);
  let shown = await page.evaluate(() => window.cloudcurves.state.curves.map((x) => x.id));
  assert.deepEqual(shown, [first]);
  // Simulate a restarted server: its curves are gone, the browser still has them.
  const res = await call(`api/curves/${first}`, { method: 'DELETE' });
  assert.equal(res.status, 200);
  assert.equal((await get('/api/curves')).curves.length, 0);
  await page.reload();
  await waitReady(page);
  const back = (await get('/api/curves')).curves;
  assert.equal(back.length, 1);
  assert.equal(back[0].id, first);
  assert.deepEqual(back[0].vertices, c.vertices);
  assert.equal(back[0].gamma, c.gamma);
  shown = await page.evaluate(() => window.cloudcurves.state.curves.length);
  assert.equal(shown, 1);
  await shot('06-reloaded.png');
});

test('the feature panel: lines when the build has Part B, a clear notice otherwise', async () => {
  const res = await call('api/features');
  if (res.status === 501) {
    assert.equal(await page.locator('#features-controls').evaluate((el) => el.disabled), true);
    assert.equal(await page.locator('#extract').isDisabled(), true);
    const notice = await page.locator('#features-unavailable').textContent();
    assert.match(notice, /not available/i);
    console.log('feature panel: backend not in this build (501); panel disabled with a notice');
    return;
  }
  assert.equal(res.status, 200);
  await page.locator('#features-live').uncheck();
  // The last is smooth: at the automatic threshold it has no feature lines (tested in C++); a
  // quarter of it picks up its rounded edges.
  await page.locator('#sigma').fill('-2');
  await page.locator('#extract').click();
  await page.waitForFunction(() => /ridge and/.test(document.getElementById('features-status').textContent), null,
    { timeout: 120000 });
  const drawn = await page.evaluate(() => (window.cloudcurves.viewer.featureObject || []).length);
  assert.ok(drawn > 0, 'no feature lines drawn');
  const latest = await (await call('api/features')).json();
  const job = await (await call(`api/features/jobs/${latest.latest}`)).json();
  assert.ok(job.lines.length > 0, 'the job has no lines');
  assert.ok(Math.abs(job.sigma - 0.25 * job.automatic_sigma) < 1e-9 * job.sigma, 'sigma is not a quarter of the automatic one');
  assert.match(await page.locator('#sigma-value').textContent(), /×0\.25 = /);
  // Colour the points by the estimate's curvature.
  const before = await page.evaluate(() => Array.from(window.cloudcurves.viewer.points.geometry.attributes.color.array.slice(0, 300)));
  await page.locator('#colour-by').selectOption('field:curvature');
  await page.waitForFunction((b) => {
    const now = window.cloudcurves.viewer.points.geometry.attributes.color.array;
    for (let i = 0; i < b.length; ++i) if (now[i] !== b[i]) return true;
    return false;
  }, before, { timeout: 30000 });
  const field = await call('api/field?name=curvature&max=1000');
  assert.equal(field.status, 200);
  assert.equal((await field.arrayBuffer()).byteLength, 4000);
  await shot('07-features.png');
});

test('without the token the API refuses and the page says what is missing', async () => {
  const res = await fetch(url + 'api/info');
  assert.equal(res.status, 401);
  assert.match((await res.json()).error, /token/);
  assert.equal((await fetch(url + 'api/curves', { headers: { Authorization: 'Bearer nope' } })).status, 403);
  const p = await context.newPage();
  await p.goto(url);
  await p.waitForFunction(() => document.body.dataset.ready, null, { timeout: 60000 });
  assert.equal(await p.evaluate(() => document.body.dataset.ready), 'error');
  assert.match(await p.locator('#status').textContent(), /token/);
  await p.close();
});
