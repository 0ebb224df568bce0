// What every browser test file needs: a `cloudcurves serve` on a fresh cloud, headless Chromium
// (Debian's /usr/bin/chromium) driven by Playwright (npm playwright-core), the API with the run's
// token, screenshots, and geometry on the cloud's point buffer. Each test file (test/e2e*.mjs,
// one CTest each) calls startSession() in its `before` and stopSession() in its `after`.
//
// Usage of a test file: node test/e2e_NAME.mjs PATH/TO/cloudcurves
// Exit 77 (CTest: skipped) when playwright-core or chromium is missing, except under CI=true.
// Screenshots go to $CLOUDCURVES_E2E_SHOTS (kept), else into the scratch folder (removed at the end).
import { spawn, execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import assert from 'node:assert/strict';

const here = dirname(fileURLToPath(import.meta.url));
export const CHROMIUM = process.env.CLOUDCURVES_CHROMIUM || '/usr/bin/chromium';
export const cli = resolve(process.argv[2] || join(here, '../../../../build/bin/cloudcurves'));

function skip(why) {
  if (process.env.CI) {
    console.error(`web e2e: FAILED (CI=true and ${why}; scripts/deps.sh and scripts/web.sh install what is needed)`);
    process.exit(1);
  }
  console.log(`web e2e: SKIPPED: ${why} (bash scripts/deps.sh && bash scripts/web.sh install it)`);
  process.exit(77);
}

let chromium;
try {
  ({ chromium } = await import('playwright-core'));
} catch (e) {
  skip('npm package playwright-core is not installed in apps/server/web');
}
if (!existsSync(CHROMIUM)) skip(`${CHROMIUM} not found (Debian package chromium)`);
if (!existsSync(cli)) {
  console.error(`web e2e: ${cli} not found`);
  process.exit(1);
}

// The state of one test file's session; filled by startSession.
export const session = {
  scratch: '', shots: '', server: null, printed: '', url: '', token: '', context: null, page: null,
  cloud: null,  // Float32Array of the page's point buffer (local frame)
  info: null,   // GET /api/info
};

// fetch of the API with the run's token, as the page sends it.
export function call(path, init = {}) {
  return fetch(session.url + path.replace(/^\//, ''),
    { ...init, headers: { ...(init.headers || {}), Authorization: `Bearer ${session.token}` } });
}

export async function get(path) {
  const res = await call(path);
  assert.ok(res.ok, `GET ${path}: ${res.status}`);
  return res.json();
}

export async function shot(name, p = session.page) {
  await p.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  await p.screenshot({ path: join(session.shots, name) });
}

export async function idle(p = session.page) {
  await p.evaluate(() => window.cloudcurves.idle());
}

// Distance from q (world) to the nearest cloud point (brute force over the point buffer).
export function nearest(q) {
  const { cloud, info } = session;
  const o = info.origin, x = q[0] - o[0], y = q[1] - o[1], z = q[2] - o[2];
  let best = Infinity;
  for (let i = 0; i < cloud.length; i += 3) {
    const d = (cloud[i] - x) ** 2 + (cloud[i + 1] - y) ** 2 + (cloud[i + 2] - z) ** 2;
    if (d < best) best = d;
  }
  return Math.sqrt(best);
}

export function length(points) {
  let l = 0;
  for (let i = 1; i < points.length; ++i) l += Math.hypot(...points[i].map((v, k) => v - points[i - 1][k]));
  return l;
}

// Total turning angle (radians) of a polyline: wrinkles add to it, a smooth curve keeps it low.
export function turning(points) {
  let t = 0;
  for (let i = 1; i + 1 < points.length; ++i) {
    const a = points[i].map((v, k) => v - points[i - 1][k]), b = points[i + 1].map((v, k) => v - points[i][k]);
    const na = Math.hypot(...a), nb = Math.hypot(...b);
    if (na === 0 || nb === 0) continue;
    t += Math.acos(Math.max(-1, Math.min(1, (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (na * nb))));
  }
  return t;
}

// A cloud point (world) on the side of the last that faces the default camera (-y), near x and z:
// a pixel to click. z is first clamped into the middle 80 % of the cloud's height at x, so that
// the point is on the side whatever the shape's profile there (the toe is lower than the cone).
export function frontPoint(x, z) {
  const { cloud, info } = session;
  let lo = Infinity, hi = -Infinity;
  for (let i = 0; i < cloud.length; i += 3) {
    if (Math.abs(cloud[i] - x) > 2) continue;
    lo = Math.min(lo, cloud[i + 2]);
    hi = Math.max(hi, cloud[i + 2]);
  }
  assert.ok(lo <= hi, `no cloud point near x=${x}`);
  const zc = Math.min(Math.max(z, lo + 0.1 * (hi - lo)), hi - 0.1 * (hi - lo));
  let best = null;
  for (let i = 0; i < cloud.length; i += 3) {
    if (Math.abs(cloud[i] - x) > 2 || Math.abs(cloud[i + 2] - zc) > 2) continue;
    if (!best || cloud[i + 1] < best[1]) best = [cloud[i], cloud[i + 1], cloud[i + 2]];
  }
  assert.ok(best, `no cloud point near x=${x} z=${zc}`);
  return best.map((v, k) => v + info.origin[k]);
}

// Opens the panel section holding `selector` (the layout closes sections that do not fit the
// window), so that the control can be used.
export async function reveal(p, selector) {
  await p.locator(selector).evaluate((el) => {
    const d = el.closest('details');
    if (d && !d.open) d.querySelector(':scope > summary').click();
  });
  await p.waitForFunction((sel) => {
    const d = document.querySelector(sel).closest('details');
    return !d || d.open;
  }, selector);
}

export async function canvasBox(p = session.page) {
  return p.locator('#canvas').boundingBox();
}

export async function clickWorld(p, world) {
  const s = await p.evaluate((w) => window.cloudcurves.screenOf(w), world);
  assert.ok(s, 'point behind the camera');
  const box = await canvasBox(p);
  await p.mouse.click(box.x + s[0], box.y + s[1]);
  await idle(p);
  return s;
}

export async function waitReady(p = session.page) {
  await p.waitForFunction(() => document.body.dataset.ready, null, { timeout: 60000 });
  assert.equal(await p.evaluate(() => document.body.dataset.ready), 'true', 'the page failed to start');
}

export async function openPage() {
  const p = await session.context.newPage();
  p.on('pageerror', (e) => console.error('page error:', e.message));
  await p.goto(session.printed);
  await waitReady(p);
  return p;
}

// Starts `cloudcurves serve` on a sample cloud and opens the page in headless Chromium.
// sample: the arguments of `cloudcurves sample` without -o (default: a 100k-point last with 0.3 mm
// of noise along the normals, so plain projections wrinkle: method.md A.6); serve: extra options.
export async function startSession({
  sample = ['last', '-n', '100000', '--noise', '0.3'], cloudName = 'last.ply', serve = [],
  // Tall enough that every section of the panel stays open (the layout at 1280x800, where the
  // sections take turns, is e2e_view.mjs's).
  viewport = { width: 1280, height: 1400 }, openFirstPage = true,
} = {}) {
  const s = session;
  s.scratch = mkdtempSync(join(tmpdir(), 'cloudcurves-e2e-'));
  s.shots = process.env.CLOUDCURVES_E2E_SHOTS || join(s.scratch, 'shots');
  mkdirSync(s.shots, { recursive: true });
  if (process.env.CLOUDCURVES_E2E_SHOTS) console.log(`web e2e: screenshots in ${s.shots}`);
  const cloudFile = join(s.scratch, cloudName);
  if (sample) execFileSync(cli, ['sample', ...sample, '-o', cloudFile, '-q']);
  s.cloudFile = cloudFile;
  s.server = spawn(cli, ['serve', ...(sample ? [cloudFile] : []), '--port', '0', '-q', ...serve],
    { stdio: ['ignore', 'pipe', 'inherit'] });
  s.printed = await new Promise((resolveUrl, reject) => {
    let out = '';
    s.server.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/\S+\/\?token=\w+/);
      if (m) resolveUrl(m[0]);
    });
    s.server.on('exit', (code) => reject(new Error(`cloudcurves serve exited with ${code}: ${out}`)));
  });
  const address = new URL(s.printed);
  s.url = `${address.origin}/`;
  s.token = address.searchParams.get('token');
  const home = await (await fetch(s.url)).text();
  assert.ok(!home.includes('cloudcurves-fallback-page'),
    'the program serves the "front end not built" page: run scripts/web.sh before building');
  await reloadCloud();
  s.context = await chromium.launchPersistentContext(join(s.scratch, 'chromium-profile'), {
    executablePath: CHROMIUM,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--no-first-run'],
    viewport,
    acceptDownloads: true,
  });
  if (openFirstPage) s.page = await openPage();
  return s;
}

// Reads /api/info and the point buffer again (after the server opened another cloud).
export async function reloadCloud() {
  session.info = await get('/api/info');
  session.cloud = new Float32Array(await (await call('api/points')).arrayBuffer());
}

export async function stopSession() {
  const s = session;
  if (s.context) await s.context.close();
  if (s.server) s.server.kill('SIGTERM');
  if (s.scratch) rmSync(s.scratch, { recursive: true, force: true });
  if (!process.env.CLOUDCURVES_E2E_SHOTS) console.log('web e2e: set CLOUDCURVES_E2E_SHOTS=DIR to keep the screenshots');
}
