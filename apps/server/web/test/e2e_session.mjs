// Browser tests of a working session: the feature panel on a stone tool (edits sent when they are
// finished, one progress bar that never goes back, the lithic drawing and the line files, a reload
// that keeps the lines and their settings), then other clouds opened without restarting the
// server (a path, an upload, bad files that leave the cloud in place), followed by a second tab.
//
// Usage: node test/e2e_session.mjs PATH/TO/cloudcurves (test/harness.mjs: skips, screenshots)
import { execFileSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { session, call, get, shot, idle, openPage, waitReady, reloadCloud, startSession, stopSession, cli } from './harness.mjs';

let page;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

before(async () => {
  await startSession({ sample: ['stone', '-n', '40000'], cloudName: 'handaxe.ply' });
  ({ page } = session);
});

after(stopSession);

// call(), once more when the connection was dropped under it (a keep-alive connection the server
// closed after its 100 requests or 2 s idle, as it does by design, docs/reliability.md).
async function ask(path) {
  try {
    return await call(path);
  } catch (e) {
    return call(path);
  }
}
async function getJson(path) {
  const res = await ask(path);
  assert.ok(res.ok, `GET ${path}: ${res.status}`);
  return res.json();
}

// Every feature job the server has made, oldest first (ids count from 1; it keeps the last 16,
// and these tests make fewer).
async function jobs() {
  const out = [];
  for (let id = 1; ; ++id) {
    const res = await ask(`api/features/jobs/${id}`);
    if (res.status === 404) return out;
    out.push(await res.json());
  }
}

async function waitLines(p = page) {
  await p.waitForFunction(() => /ridge and/.test(document.getElementById('features-status').textContent), null,
    { timeout: 180000 });
}

// Records the bar's value in the page every few milliseconds (window.__bar).
async function recordBar(id, p = page) {
  await p.evaluate((id) => {
    window.__bar = [];
    clearInterval(window.__barTimer);
    window.__barTimer = setInterval(() => window.__bar.push(document.getElementById(id).value), 5);
  }, id);
}
async function stopBar(p = page) {
  return p.evaluate(() => {
    clearInterval(window.__barTimer);
    return window.__bar;
  });
}

const nonDecreasing = (values, what) => {
  for (let i = 1; i < values.length; ++i)
    assert.ok(values[i] >= values[i - 1], `${what} went back from ${values[i - 1]} to ${values[i]} at ${i}: ${values.join(' ')}`);
};

test('typing "15" into M key by key starts jobs with M = 15 only', async () => {
  const field = page.locator('#neighbours');
  await field.click();
  await field.press('Control+a');
  await page.keyboard.type('15', { delay: 200 });  // a person typing: 200 ms between the keys
  await waitLines();
  await field.press('Enter');  // the edit ends: nothing new to send
  await sleep(500);
  const seen = await jobs();
  assert.ok(seen.length >= 1, 'no job was started');
  assert.deepEqual(seen.map((j) => j.params.neighbours), seen.map(() => 15), `jobs: ${seen.map((j) => j.params.neighbours)}`);
  assert.equal(seen.length, 1, `${seen.length} jobs for one edit`);
  console.log(`M typed as "15": ${seen.length} job, M = ${seen[0].params.neighbours}, ${seen[0].lines.length} lines`);
  await shot('s01-features.png');
});

test('one progress bar over the whole job, never moving back', async () => {
  const before = (await jobs()).length;
  await recordBar('features-progress');
  await page.locator('#neighbours').fill('20');  // new estimates: every stage runs
  await page.locator('#neighbours').press('Enter');
  // Meanwhile the server's own fraction, polled as fast as it answers. The new job is the next id
  // (ids count from 1), asked for directly: listing every job on each try took long enough, on a
  // quiet machine, for a 40k-point job to be past its estimates when first seen.
  const job = before + 1;
  let s = null;
  for (let i = 0; i < 2000 && !s; ++i) {
    const res = await ask(`api/features/jobs/${job}`);
    if (res.ok) s = await res.json();
    else await sleep(2);
  }
  assert.ok(s, 'no job started');
  const server = [s.progress];
  while (s.state === 'running') {
    s = await getJson(`/api/features/jobs/${job}`);
    server.push(s.progress);
  }
  assert.equal(s.state, 'done');
  await waitLines();
  await sleep(100);
  const bar = await stopBar();
  nonDecreasing(server, 'the job\'s progress');
  assert.equal(server[server.length - 1], 1);
  // The page's bar: from the new job's 0 to 1, never back.
  const start = bar.lastIndexOf(0);
  assert.ok(start >= 0, 'the bar never restarted');
  const run = bar.slice(start);
  nonDecreasing(run, 'the bar');
  assert.equal(run[run.length - 1], 1);
  const distinct = [...new Set(server.map((v) => v.toFixed(2)))];
  console.log(`progress polled ${server.length} times: ${distinct.join(' ')}`);
  assert.ok(distinct.length >= 3, 'the bar only jumped from 0 to 1');
});

async function download(buttonId, file) {
  const [dl] = await Promise.all([page.waitForEvent('download'), page.locator(`#${buttonId}`).click()]);
  const path = join(session.scratch, file);
  await dl.saveAs(path);
  assert.equal(dl.suggestedFilename(), file);
  return readFileSync(path, 'utf8');
}

test('the lithic drawing in the page and the files of `cloudcurves features`', async () => {
  const { latest } = await get('/api/features');
  const job = await get(`/api/features/jobs/${latest}`);
  assert.ok(job.lines.length > 0, 'the stone has no lines');
  await page.locator('#drawing-preview').click();
  await page.waitForFunction(() => {
    const img = document.getElementById('drawing-preview-img');
    return !img.hidden && img.complete && img.naturalWidth > 0;
  }, null, { timeout: 60000 });
  const size = await page.locator('#drawing-preview-img').boundingBox();
  assert.ok(size.width > 100 && size.height > 50, `preview ${size.width} x ${size.height}`);
  await shot('s02-drawing-preview.png');

  const svg = await download('drawing-svg', 'illustration.svg');
  for (const view of ['front', 'back']) assert.match(svg, new RegExp(`<g id="${view}"`), `no ${view} view`);
  assert.doesNotMatch(svg, /<g id="left"/);
  assert.match(svg, /<g id="scale-bar"[\s\S]*<text[^>]*>\d+(\.\d+)? mm<\/text>/, 'no scale bar in mm');
  assert.match(svg, /class="outline"/);
  assert.doesNotMatch(svg, /stroke="#(1f5fc8|d62728)"/, 'lithic lines are black');
  // Each path VIEW-lineK draws the job's lines[K]: none beyond them. The faces leave out the lines
  // along the rim (the outline draws them); with the profiles every line but a few specks is in
  // some view (on this stone 90 to 92 of 93 at M 15 to 30).
  const linesIn = (text) => new Set([...text.matchAll(/id="(?:front|back|left|right)-line(\d+)"/g)].map((m) => Number(m[1])));
  const faces = linesIn(svg);
  assert.ok(Math.max(...faces) < job.lines.length, 'a path for a line the job does not have');
  const res = await call('api/features/illustration.svg?views=front,back,left,right');
  assert.equal(res.headers.get('x-feature-lines'), String(job.lines.length));
  const all = linesIn(await res.text());
  console.log(`illustration.svg: ${faces.size} of the job's ${job.lines.length} lines in front and back, ${all.size} with the profiles`);
  assert.ok(Math.max(...all) < job.lines.length, 'a path for a line the job does not have');
  assert.ok(all.size >= 0.95 * job.lines.length, `only ${all.size} of ${job.lines.length} lines drawn in the four views`);

  // The analysis style with a profile: coloured lines over shading.
  await page.locator('#drawing-style').selectOption('analysis');
  await page.locator('#view-left').check();
  const analysis = await download('drawing-svg', 'illustration.svg');
  assert.match(analysis, /<g id="left"/);
  assert.match(analysis, /id="shading"/);
  await page.waitForFunction(() => document.getElementById('drawing-preview-img').complete);
  await shot('s03-drawing-analysis.png');
  await page.locator('#drawing-style').selectOption('lithic');
  await page.locator('#view-left').uncheck();

  const lines = JSON.parse(await download('lines-json', 'lines.json'));
  assert.equal(lines.lines.filter((l) => l.points.length >= 2).length, job.lines.length);
  assert.equal(lines.parameters.neighbours, 20);
  assert.equal(lines.parameters.cloud, 'handaxe.ply');

  // DXF: group code and value lines in pairs; one POLYLINE per line with its VERTEXes, then EOF.
  const rows = (await download('lines-dxf', 'lines.dxf')).split(/\r?\n/).map((r) => r.trim());
  if (rows[rows.length - 1] === '') rows.pop();
  assert.equal(rows.length % 2, 0, 'odd number of DXF lines');
  let polylines = 0, vertices = 0;
  const layers = new Set();
  for (let i = 0; i < rows.length; i += 2) {
    assert.match(rows[i], /^-?\d+$/, `row ${i} is not a group code: ${rows[i]}`);
    if (rows[i] === '0' && rows[i + 1] === 'POLYLINE') ++polylines;
    if (rows[i] === '0' && rows[i + 1] === 'VERTEX') ++vertices;
    if (rows[i] === '8') layers.add(rows[i + 1]);
  }
  assert.equal(rows[rows.length - 1], 'EOF');
  assert.equal(polylines, job.lines.length);
  assert.equal(vertices, job.lines.reduce((n, l) => n + l.points.length, 0));
  for (const l of layers) assert.match(l, /^(RIDGES|VALLEYS)(_SHARP)?$|^0$/);
});

test('a reload shows the same lines with the same settings, without a new job', async () => {
  await page.locator('#sigma').fill('-0.5');
  await page.locator('#axis-local').uncheck();
  await page.locator('#axis-z').check();  // slabs along x, y and z now... x and y were unticked
  await page.locator('#axis-x').check();
  // Latest wins: the last of these edits' jobs finishes with slabs along x and z.
  for (let i = 0; ; ++i) {
    const { latest } = await get('/api/features');
    const j = await get(`/api/features/jobs/${latest}`);
    if (j.state === 'done' && JSON.stringify(j.params.axes) === '["x","z"]' && Math.abs(j.params.sigma_factor - 2 ** -0.5) < 1e-9) break;
    assert.ok(i < 600, 'the last edit\'s job did not finish');
    await sleep(100);
  }
  await waitLines();
  await sleep(600);
  const controls = () => page.evaluate(() => ({
    sigma: document.getElementById('sigma').value,
    neighbours: document.getElementById('neighbours').value,
    slice: document.getElementById('slice').value,
    axes: ['local', 'x', 'y', 'z'].filter((a) => document.getElementById(`axis-${a}`).checked),
    status: document.getElementById('features-status').textContent,
    segments: (window.cloudcurves.viewer.featureObject || [])  // ridges, valleys: [halo, line] each
      .reduce((n, g) => n + g.objects[1].geometry.attributes.instanceStart.count, 0),
  }));
  const before = await controls();
  const jobsBefore = (await jobs()).length;
  const { latest } = await get('/api/features');
  const job = await get(`/api/features/jobs/${latest}`);
  assert.equal(job.params.neighbours, 20);
  assert.deepEqual(job.params.axes, ['x', 'z']);
  await page.reload();
  await waitReady(page);
  const afterReload = await controls();
  assert.deepEqual(afterReload, before);
  assert.equal(afterReload.segments, job.lines.reduce((n, l) => n + l.points.length - 1, 0), 'not the job\'s lines');
  await sleep(1000);
  assert.equal((await jobs()).length, jobsBefore, 'the reload started a job');
  await shot('s04-reloaded-features.png');
});

// A second cloud: the sample last, beside the stone.
let lastFile;
test('opening another cloud by path asks about unsaved curves, then replaces everything', async () => {
  lastFile = join(session.scratch, 'last.ply');
  execFileSync(cli, ['sample', 'last', '-n', '30000', '-o', lastFile, '-q']);
  const first = await get('/api/info');
  // A curve on the stone: one click in the middle of the view.
  const box = await page.locator('#canvas').boundingBox();
  await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
  await idle();
  assert.equal((await get('/api/curves')).curves.length, 1, 'the click did not make a curve');
  const tab = await openPage();  // a second tab, to follow the switch

  await page.locator('#open-cloud summary').click();
  await page.locator('#open-path').fill(lastFile);
  await page.locator('#open-path-button').click();
  await page.locator('#discard-dialog').waitFor({ state: 'visible' });
  assert.match(await page.locator('#discard-text').textContent(), /1 curve drawn on handaxe\.ply/);
  await shot('s05-discard-dialog.png');
  await page.locator('#discard-cancel').click();
  await sleep(300);
  assert.equal((await get('/api/info')).cloud_id, first.cloud_id, 'cancel opened the cloud');

  await recordBar('open-progress');
  await page.locator('#open-path-button').click();
  await page.locator('#discard-go').click();
  await page.waitForFunction(() => window.cloudcurves.state.info && window.cloudcurves.state.info.name === 'last.ply',
    null, { timeout: 60000 });
  const bar = await stopBar();
  nonDecreasing(bar.slice(bar.lastIndexOf(0)), 'the open progress bar');
  const info = await get('/api/info');
  assert.equal(info.name, 'last.ply');
  assert.notEqual(info.cloud_id, first.cloud_id);
  assert.equal(info.points, 30000);
  assert.equal((await get('/api/curves')).curves.length, 0, 'the stone\'s curve stayed');
  const shown = await page.evaluate(() => ({
    points: window.cloudcurves.state.shownPoints,
    curves: window.cloudcurves.state.curves.length,
    lines: (window.cloudcurves.viewer.featureObject || []).length,
    status: document.getElementById('open-status').textContent,
  }));
  assert.equal(shown.points, 30000);
  assert.equal(shown.curves, 0);
  assert.equal(shown.lines, 0, 'the stone\'s feature lines are still drawn');
  assert.match(shown.status, /opened last\.ply: 30,000 points/);
  assert.equal((await call('api/features/lines.json')).status, 409, 'the old job is still served');
  await reloadCloud();
  await shot('s06-opened-by-path.png');
  // The other tab follows within a few seconds.
  await tab.waitForFunction(() => window.cloudcurves.state.info && window.cloudcurves.state.info.name === 'last.ply',
    null, { timeout: 15000 });
  await tab.waitForFunction(() => window.cloudcurves.state.shownPoints === 30000, null, { timeout: 30000 });
  await tab.close();
});

test('uploading a cloud shows its progress and opens it', async () => {
  const file = join(session.scratch, 'patch upload.ply');
  execFileSync(cli, ['sample', 'patch', '-n', '20000', '-o', file, '-q']);
  // The upload throttled to 1 MB/s (Chromium's network emulation), so that it takes a moment
  // whatever the machine: on a quiet one the whole open took less than the bar's first update.
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Network.enable');
  await cdp.send('Network.emulateNetworkConditions',
    { offline: false, latency: 0, downloadThroughput: -1, uploadThroughput: 1024 * 1024 });
  await recordBar('open-progress');
  await page.locator('#open-file').setInputFiles(file);
  await page.waitForFunction(() => window.cloudcurves.state.info && window.cloudcurves.state.info.name === 'patch upload.ply',
    null, { timeout: 60000 });
  const bar = await stopBar();
  await cdp.send('Network.emulateNetworkConditions', { offline: false, latency: 0, downloadThroughput: -1, uploadThroughput: -1 });
  await cdp.detach();
  const run = bar.slice(bar.lastIndexOf(0));  // from this upload's start
  nonDecreasing(run, 'the upload progress bar');
  assert.ok(run.some((v) => v > 0 && v < 1), 'the bar went from 0 to 1 at once');
  console.log(`upload bar: ${[...new Set(run.map((v) => v.toFixed(2)))].join(' ')}`);
  const info = await get('/api/info');
  assert.equal(info.name, 'patch upload.ply');
  assert.equal(info.points, 20000);
  // The name comes with /api/info, the points after their own fetch: wait for them (under load
  // the check ran between the two and saw the old cloud's 30000).
  await page.waitForFunction(() => window.cloudcurves.state.shownPoints === 20000, null, { timeout: 30000 });
  await reloadCloud();
  await shot('s07-uploaded.png');
});

test('a bad file leaves the cloud in place and says what is wrong with it', async () => {
  const before = await get('/api/info');
  const bad = join(session.scratch, 'broken.ply');
  writeFileSync(bad, 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n2\n');
  await page.locator('#open-path').fill(bad);
  await page.locator('#open-path-button').click();
  await page.waitForFunction(() => document.getElementById('open-status').classList.contains('error'), null, { timeout: 30000 });
  const message = await page.locator('#open-status').textContent();
  assert.match(message, /broken\.ply/);
  console.log(`bad file: ${message}`);
  assert.equal((await get('/api/info')).cloud_id, before.cloud_id);
  await shot('s08-bad-file.png');
  // The same by upload, and a file that is not there.
  const nan = join(session.scratch, 'nan.xyz');
  writeFileSync(nan, 'nan nan nan\nnan 0 1\n');
  await page.locator('#open-file').setInputFiles(nan);
  await page.waitForFunction(() => /nan\.xyz/.test(document.getElementById('open-status').textContent)
    && document.getElementById('open-status').classList.contains('error'), null, { timeout: 30000 });
  assert.match(await page.locator('#open-status').textContent(), /NaN/);
  await page.locator('#open-path').fill(join(session.scratch, 'missing.ply'));
  await page.locator('#open-path-button').click();
  await page.waitForFunction(() => /missing\.ply: no such file/.test(document.getElementById('open-status').textContent),
    null, { timeout: 30000 });
  const after = await get('/api/info');
  assert.equal(after.cloud_id, before.cloud_id);
  assert.equal(await page.evaluate(() => window.cloudcurves.state.shownPoints), before.points);
});
