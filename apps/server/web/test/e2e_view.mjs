// Browser tests of the view (docs/web.md, "The view"): eye-dome lighting shows the surface, curves
// stay whole on it (the inactive ones too), the legend shows the colour map's range, one colour
// convention (ridges red, valleys blue, curve colours stable per id), the panel at 1280x800 and on
// tablets (touch orbit), and the level of detail's mechanics (a prefix while moving, all points
// when still; a vertex drag reuses the points' image). No timings are asserted:
// bench/web_render_bench.mjs measures them.
//
// Usage: node test/e2e_view.mjs PATH/TO/cloudcurves (test/harness.mjs: skips, screenshots)
import { writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import {
  session, call, get, shot, idle, frontPoint, canvasBox, clickWorld, openPage, waitReady, startSession, stopSession,
  CHROMIUM, reveal,
} from './harness.mjs';

let page, info;

before(async () => {
  await startSession({ viewport: { width: 1280, height: 800 } });
  ({ page, info } = session);
});

after(stopSession);

// The canvas as the user sees it, read back right after a synchronous frame: {w, h, rgb} with rows
// from the top.
async function grab(p = page) {
  const { w, h, data } = await p.evaluate(() => {
    const v = window.cloudcurves.viewer;
    v.renderNow();
    const gl = v.renderer.getContext();
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const rgb = new Uint8Array(w * h * 3);
    for (let y = 0; y < h; ++y) for (let x = 0; x < w; ++x) {
      const s = 4 * ((h - 1 - y) * w + x), d = 3 * (y * w + x);
      rgb[d] = px[s];
      rgb[d + 1] = px[s + 1];
      rgb[d + 2] = px[s + 2];
    }
    let bin = '';
    for (let i = 0; i < rgb.length; i += 0x8000) bin += String.fromCharCode(...rgb.subarray(i, i + 0x8000));
    return { w, h, data: btoa(bin) };
  });
  return { w, h, rgb: Buffer.from(data, 'base64') };
}

const BACKGROUND = [0x1d, 0x20, 0x25];
const luminance = (img, i) => 0.2126 * img.rgb[3 * i] + 0.7152 * img.rgb[3 * i + 1] + 0.0722 * img.rgb[3 * i + 2];
const isBackground = (img, i) => BACKGROUND.every((c, k) => Math.abs(img.rgb[3 * i + k] - c) <= 3);

// 5th to 95th percentile of the luminance over the pixels of the cloud (`mask`: pixel indices).
function spread(img, mask) {
  const l = mask.map((i) => luminance(img, i)).sort((a, b) => a - b);
  return l[Math.floor(0.95 * (l.length - 1))] - l[Math.floor(0.05 * (l.length - 1))];
}

function hexRgb(hex) {
  const v = parseInt(hex.slice(1), 16);
  return [v >> 16 & 255, v >> 8 & 255, v & 255];
}

// Fraction of `screen` points (CSS px) with a pixel within `r` px whose colour is within `tol` of `rgb`.
function colourAlong(img, screen, rgb, r = 2, tol = 60) {
  let found = 0, n = 0;
  for (const s of screen) {
    if (!s) continue;
    const cx = Math.round(s[0]), cy = Math.round(s[1]);
    if (cx < r || cy < r || cx >= img.w - r || cy >= img.h - r) continue;
    ++n;
    search: for (let dy = -r; dy <= r; ++dy) for (let dx = -r; dx <= r; ++dx) {
      const i = 3 * ((cy + dy) * img.w + cx + dx);
      if (Math.hypot(img.rgb[i] - rgb[0], img.rgb[i + 1] - rgb[1], img.rgb[i + 2] - rgb[2]) < tol) {
        ++found;
        break search;
      }
    }
  }
  assert.ok(n > 10, `only ${n} curve points on the screen`);
  return found / n;
}

async function setShading(strength) {
  await page.locator('#shading').fill(String(strength));
}

test('eye-dome lighting shows the surface: the shaded last spreads its luminance far more than the flat one', async () => {
  await page.locator('#colour-by').selectOption('clay');
  await setShading(0);
  const flat = await grab();
  await shot('view-01-clay-flat.png');
  await setShading(1);
  const shaded = await grab();
  await shot('view-02-clay-shaded.png');
  const mask = [];
  for (let i = 0; i < flat.w * flat.h; ++i) if (!isBackground(flat, i)) mask.push(i);
  assert.ok(mask.length > 0.1 * flat.w * flat.h, `the last covers only ${mask.length} pixels`);
  const s0 = spread(flat, mask), s1 = spread(shaded, mask);
  console.log(`clay: luminance spread (5th-95th percentile) flat ${s0.toFixed(1)}, shaded ${s1.toFixed(1)} over ${mask.length} px`);
  assert.ok(s1 > 3 * s0 && s1 > 40, `shaded spread ${s1} vs flat ${s0}`);
  // On the height map the colours have their own spread; the shaded to flat luminance ratio shows
  // the shading alone: some of the last much darker, its faces to the eye as bright as flat.
  await page.locator('#colour-by').selectOption('height');
  await setShading(0);
  const h0 = await grab();
  await setShading(1);
  const h1 = await grab();
  const ratio = mask.filter((i) => luminance(h0, i) > 20).map((i) => luminance(h1, i) / luminance(h0, i)).sort((a, b) => a - b);
  const q = (f) => ratio[Math.floor(f * (ratio.length - 1))];
  console.log(`height map: shaded / flat luminance, 5th percentile ${q(0.05).toFixed(2)}, median ${q(0.5).toFixed(2)}, 95th ${q(0.95).toFixed(2)}`);
  assert.ok(q(0.05) < 0.85 && q(0.95) > 0.95, 'the shading does not vary over the height map');
  await shot('view-03-height-shaded.png');
});

let first, second;

test('curves on the surface are drawn whole in their colour, the inactive one too; hidden parts faintly', async () => {
  await page.locator('#gamma').fill('0');  // every node on the cloud
  for (const x of [-70, 10, 90]) await clickWorld(page, frontPoint(x, 30 + x / 10));
  await page.locator('#new-curve').click();
  for (const x of [-60, 0, 60]) await clickWorld(page, frontPoint(x, 10));
  const { curves } = await get('/api/curves');
  assert.equal(curves.length, 2);
  [first, second] = curves;
  const along = async (c) => {
    const pts = [];
    for (let i = 1; i < c.points.length; ++i) for (let t = 0; t < 1; t += 0.25)
      pts.push(c.points[i - 1].map((v, k) => v + t * (c.points[i][k] - v)));
    return page.evaluate((list) => list.map((p) => window.cloudcurves.screenOf(p)), pts);
  };
  const colours = await page.evaluate(() => Object.fromEntries(window.cloudcurves.state.curves.map((c) => [c.id, c.colour])));
  const img = await grab();
  await shot('view-04-two-curves.png');
  for (const c of [first, second]) {
    const f = colourAlong(img, await along(c), hexRgb(colours[c.id]));
    console.log(`${c.id} (${c.id === second.id ? 'active' : 'inactive'}): its colour along ${(100 * f).toFixed(0)}% of its screen path`);
    assert.ok(f > 0.9, `${c.id}: its colour is present along only ${(100 * f).toFixed(0)}% of its path`);
  }
  // Seen from behind, the surface hides the curves: their full colour is gone, a faint trace stays.
  const behind = await page.evaluate(() => {
    const v = window.cloudcurves.viewer, c = v.camera, t = v.controls.target;
    const saved = c.position.clone();
    c.position.set(2 * t.x - c.position.x, 2 * t.y - c.position.y, c.position.z);
    c.lookAt(t);
    v.controls.update();
    return [saved.x, saved.y, saved.z];
  });
  const back = await grab();
  await shot('view-05-from-behind.png');
  const f = colourAlong(back, await along(first), hexRgb(colours[first.id]), 1, 40);
  console.log(`from behind: full colour along ${(100 * f).toFixed(0)}% of ${first.id}`);
  assert.ok(f < 0.3, `the hidden curve is drawn at full strength along ${(100 * f).toFixed(0)}% of its path`);
  const tinted = colourAlong(back, await along(first), hexRgb(colours[first.id]), 1, 150);
  assert.ok(tinted > 0.5, `the hidden curve leaves no faint trace (${(100 * tinted).toFixed(0)}%)`);
  await page.evaluate((p) => {
    const v = window.cloudcurves.viewer;
    v.camera.position.set(...p);
    v.camera.lookAt(v.controls.target);
    v.controls.update();
  }, behind);
});

test('the legend shows the colour map with its range: height, and curvature centred on 0', async () => {
  await page.locator('#colour-by').selectOption('height');
  const legend = page.locator('#legend');
  assert.ok(await legend.isVisible());
  const lo = Number(await legend.getAttribute('data-lo')), hi = Number(await legend.getAttribute('data-hi'));
  // the shown points' height range (the buffer is the whole cloud here)
  let zmin = Infinity, zmax = -Infinity;
  for (let i = 2; i < session.cloud.length; i += 3) {
    zmin = Math.min(zmin, session.cloud[i]);
    zmax = Math.max(zmax, session.cloud[i]);
  }
  zmin += info.origin[2];
  zmax += info.origin[2];
  assert.ok(Math.abs(lo - zmin) < 1e-3 && Math.abs(hi - zmax) < 1e-3, `legend ${lo}..${hi}, heights ${zmin}..${zmax}`);
  assert.equal(Number(await page.locator('#legend-lo').textContent()).toPrecision(2), zmin.toPrecision(2));
  assert.equal(Number(await page.locator('#legend-hi').textContent()).toPrecision(2), zmax.toPrecision(2));
  assert.match(await page.locator('#legend-name').textContent(), /height z/);
  await page.locator('#colour-by').selectOption('clay');
  assert.equal(await legend.isVisible(), false, 'a legend for one plain colour');

  if ((await call('api/features')).status === 501) {
    console.log('legend: feature lines not in this build; the curvature legend is not checked');
    return;
  }
  await reveal(page, '#features-live');
  await page.locator('#features-live').uncheck();
  await page.locator('#sigma').fill('-2');
  await page.locator('#extract').click();
  await page.waitForFunction(() => /ridge and/.test(document.getElementById('features-status').textContent), null,
    { timeout: 120000 });
  await reveal(page, '#colour-by');
  await page.locator('#colour-by').selectOption('field:curvature');
  await page.waitForFunction(() => document.getElementById('legend').dataset.kind === 'diverging', null, { timeout: 30000 });
  const values = new Float32Array(await (await call('api/field?name=curvature')).arrayBuffer())
    .filter(Number.isFinite).sort();
  const p = (q) => values[Math.floor(q * (values.length - 1))];
  const scale = Math.max(-p(0.02), p(0.98));
  const dlo = Number(await legend.getAttribute('data-lo')), dhi = Number(await legend.getAttribute('data-hi'));
  assert.ok(Math.abs(dhi - scale) < 1e-6 * scale && Math.abs(dlo + scale) < 1e-6 * scale, `legend ${dlo}..${dhi}, expected +-${scale}`);
  assert.equal(await page.locator('#legend-mid').textContent(), '0');
  assert.match(await page.locator('#legend-name').textContent(), /valley.*ridge/);
  await shot('view-06-curvature-legend.png');
});

const hue = ([r, g, b]) => {
  const mx = Math.max(r, g, b), mn = Math.min(r, g, b), d = mx - mn;
  if (d < 40) return null;  // grey or white: no hue
  const h = mx === r ? ((g - b) / d) % 6 : mx === g ? (b - r) / d + 2 : (r - g) / d + 4;
  return (h * 60 + 360) % 360;
};
const hueDistance = (a, b) => Math.min(Math.abs(a - b), 360 - Math.abs(a - b));

test('one colour convention: ridges red and valleys blue everywhere, curves in other colours, stable per id', async () => {
  const { RIDGE, VALLEY, CURVE_PALETTE, divergingColour } = await import('../src/colours.js');
  const rgb255 = (c) => c.map((v) => Math.round(v * 255));
  // the curvature map's ends are the feature lines' colours
  assert.deepEqual(rgb255(divergingColour(1)), hexRgb(RIDGE));
  assert.deepEqual(rgb255(divergingColour(-1)), hexRgb(VALLEY));
  assert.ok(hueDistance(hue(hexRgb(RIDGE)), 0) < 15, 'ridges are not red');
  assert.ok(hueDistance(hue(hexRgb(VALLEY)), 225) < 20, 'valleys are not blue');
  for (const c of CURVE_PALETTE) {
    const h = hue(hexRgb(c));
    if (h === null) continue;
    assert.ok(hueDistance(h, hue(hexRgb(RIDGE))) > 25 && hueDistance(h, hue(hexRgb(VALLEY))) > 25, `${c} is near ridge or valley`);
  }
  const drawn = await page.evaluate(() => (window.cloudcurves.viewer.featureObject || [])
    .map((g) => ({ kind: g.kind, colour: '#' + g.objects[1].material.color.getHexString() })));
  for (const g of drawn) assert.equal(g.colour, g.kind === 'ridge' ? RIDGE : VALLEY, `${g.kind} lines drawn ${g.colour}`);
  // each curve keeps its colour over a reload and over Load design
  const shown = async () => page.evaluate(() => Object.fromEntries(window.cloudcurves.state.curves.map((c) =>
    [c.id, { listed: getComputedStyle(document.querySelector(`#curve-list li[data-id="${c.id}"] .swatch`)).backgroundColor,
      drawn: '#' + window.cloudcurves.viewer.curveObjects.get(c.id).lines[1].material.color.getHexString() }])));
  const before = await shown();
  assert.equal(Object.keys(before).length, 2);
  assert.notEqual(before[first.id].drawn, before[second.id].drawn, 'two curves in one colour');
  await page.reload();
  await waitReady(page);
  assert.deepEqual(await shown(), before, 'colours changed over a reload');
  const design = await get('/api/design');
  const file = join(session.scratch, 'design.json');
  writeFileSync(file, JSON.stringify({ ...design, polylines: [...design.polylines].reverse() }));
  await page.locator('#design-file').setInputFiles(file);
  await page.waitForFunction(() => /loaded 2 curve/.test(document.getElementById('status').textContent), null, { timeout: 30000 });
  await idle();
  assert.deepEqual(await shown(), before, 'colours changed after Load design (curves in another order)');
});

// Every control of the panel, visible ones only, with its box.
async function controls(p, within) {
  return p.evaluate((sel) => Array.from(document.querySelectorAll(`${sel} button, ${sel} input, ${sel} select, ${sel} summary`))
    .filter((e) => e.offsetParent !== null && e.type !== 'file' && getComputedStyle(e).visibility !== 'hidden'
      && (e.tagName === 'SUMMARY' || !e.closest('details:not([open])')))  // a closed section's contents are not shown
    .map((e) => {
      const r = e.getBoundingClientRect();
      return { what: e.id || e.textContent.trim() || e.tagName, top: r.top, bottom: r.bottom, left: r.left, right: r.right };
    }), within);
}

test('at 1280x800 every control is reachable without scrolling: headers always, each section when open', async () => {
  await page.setViewportSize({ width: 1280, height: 800 });
  await page.reload();  // as the page starts (the tests before opened sections of their own)
  await waitReady(page);
  const sections = await page.evaluate(() => Array.from(document.querySelectorAll('#panel details.section')).map((d) => d.id));
  assert.ok(sections.length >= 4);
  const inside = (c) => c.top >= 0 && c.bottom <= 800 && c.left >= 0 && c.right <= 1280;
  // as the page starts: no scrolling, the open sections' controls inside
  const start = await controls(page, '#panel');
  assert.equal(await page.evaluate(() => document.getElementById('panel').scrollTop), 0);
  for (const c of start) assert.ok(inside(c), `${c.what} at ${c.top}..${c.bottom} is outside the window`);
  for (const id of sections) {
    await page.locator(`#${id} > summary`).evaluate((s) => s.parentElement.open || s.click());
    await page.waitForFunction((i) => document.getElementById(i).open, id);
    const panel = await page.evaluate(() => {
      const p = document.getElementById('panel');
      return { overflow: p.scrollHeight - p.clientHeight, top: p.scrollTop };
    });
    assert.ok(panel.overflow <= 1 && panel.top === 0, `with ${id} open the panel scrolls (${panel.overflow} px)`);
    const mine = await controls(page, `#${id}`);
    assert.ok(mine.length > 1, `${id}: no controls visible once opened`);
    for (const c of [...mine, ...await controls(page, '#panel summary')]) assert.ok(inside(c), `${id}: ${c.what} at ${c.top}..${c.bottom}`);
  }
  await shot('view-07-1280x800.png');
  // all sections closed: only the headers, all visible
  for (const id of sections) await page.locator(`#${id}`).evaluate((d) => (d.open = false));
  for (const c of await controls(page, '#panel')) assert.ok(inside(c), `${c.what} outside the window`);
  for (const id of sections) await page.locator(`#${id}`).evaluate((d) => (d.open = true));
});

test('a section opened stays open though the panel is refitted before its toggle event', async () => {
  await page.setViewportSize({ width: 1280, height: 800 });
  await page.reload();
  await waitReady(page);
  const closed = await page.evaluate(() => Array.from(document.querySelectorAll('#panel details.section'))
    .filter((d) => !d.open).map((d) => d.id));
  assert.ok(closed.length >= 1, 'every section fits at 1280x800: nothing to open');
  for (const id of closed) {
    // the click opens it now and fires 'toggle' a task later; the resize refits in between, as a
    // ResizeObserver callback may
    await page.locator(`#${id} > summary`).evaluate((s) => {
      s.click();
      window.dispatchEvent(new Event('resize'));
    });
    await page.evaluate(() => new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(done))));
    assert.ok(await page.locator(`#${id}`).evaluate((d) => d.open), `${id} closed again by the refit`);
  }
});

test('tablets: the view takes at least 60% of the screen, the panel is a drawer, touch orbits', async () => {
  const { chromium } = await import('playwright-core');
  const browser = await chromium.launch({ executablePath: CHROMIUM, headless: true, args: ['--no-sandbox', '--disable-gpu'] });
  try {
    for (const viewport of [{ width: 1024, height: 768 }, { width: 768, height: 1024 }]) {
      const context = await browser.newContext({ viewport, hasTouch: true });
      const p = await context.newPage();
      p.on('pageerror', (e) => console.error('page error:', e.message));
      await p.goto(session.printed);
      await waitReady(p);
      const name = `${viewport.width}x${viewport.height}`;
      const box = await canvasBox(p);
      const share = box.width * box.height / (viewport.width * viewport.height);
      console.log(`${name}: the view is ${box.width}x${box.height}, ${(100 * share).toFixed(0)}% of the screen`);
      assert.ok(share >= 0.6, `${name}: the view is ${(100 * share).toFixed(0)}% of the screen`);
      await shot(`view-08-${name}.png`, p);
      // the panel opens and closes with the toggle, over the view or beside it
      const panelShown = () => p.locator('#panel').isVisible();
      const was = await panelShown();
      await p.locator('#panel-toggle').tap();
      assert.equal(await panelShown(), !was);
      await shot(`view-09-${name}-toggled.png`, p);
      if (!(await panelShown())) await p.locator('#panel-toggle').tap();
      for (const c of await controls(p, '#panel summary')) assert.ok(c.bottom <= viewport.height, `${name}: ${c.what} below the screen`);
      await p.locator('#panel-toggle').tap();
      assert.equal(await panelShown(), false);
      // one finger orbits
      const cam = () => p.evaluate(() => window.cloudcurves.viewer.camera.position.toArray());
      const c0 = await cam();
      const b = await canvasBox(p);
      const cdp = await context.newCDPSession(p);
      const x = b.x + b.width * 0.15, y = b.y + b.height * 0.2;  // off the cloud and its handles
      await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: [{ x, y }] });
      for (let i = 1; i <= 10; ++i) await cdp.send('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: [{ x: x + 12 * i, y }] });
      await cdp.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
      // The camera follows over frames: wait for it (or time out and report) instead of a fixed
      // pause that a loaded machine may not fill with frames.
      await p.waitForFunction((from) => {
        const c = window.cloudcurves.viewer.camera.position.toArray();
        return Math.hypot(...c.map((v, k) => v - from[k])) > 1;
      }, c0, { timeout: 10000 }).catch(() => {});
      const c1 = await cam();
      const moved = Math.hypot(...c1.map((v, k) => v - c0[k]));
      assert.ok(moved > 1, `${name}: a touch drag moved the camera by ${moved}`);
      await context.close();
    }
  } finally {
    await browser.close();
  }
});

test('level of detail: a prefix of the shuffled points while the view moves, all of them when still', async () => {
  const total = info.points;
  // the shuffled order: the first tenth of the buffer covers the whole cloud evenly
  const prefix = await page.evaluate(() => {
    const a = window.cloudcurves.viewer.points.geometry.attributes.position.array;
    const n = Math.floor(a.length / 30), lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity], mean = [0, 0, 0];
    for (let i = 0; i < n; ++i) for (let k = 0; k < 3; ++k) {
      lo[k] = Math.min(lo[k], a[3 * i + k]);
      hi[k] = Math.max(hi[k], a[3 * i + k]);
      mean[k] += a[3 * i + k] / n;
    }
    return { lo, hi, mean };
  });
  const all = { lo: [Infinity, Infinity, Infinity], hi: [-Infinity, -Infinity, -Infinity], mean: [0, 0, 0] };
  for (let i = 0; i < session.cloud.length; i += 3) for (let k = 0; k < 3; ++k) {
    all.lo[k] = Math.min(all.lo[k], session.cloud[i + k]);
    all.hi[k] = Math.max(all.hi[k], session.cloud[i + k]);
    all.mean[k] += session.cloud[i + k] / total;
  }
  for (let k = 0; k < 3; ++k) {
    const size = all.hi[k] - all.lo[k];
    assert.ok(prefix.hi[k] - prefix.lo[k] > 0.95 * size, `axis ${k}: the prefix spans ${prefix.hi[k] - prefix.lo[k]} of ${size}`);
    assert.ok(Math.abs(prefix.mean[k] - all.mean[k]) < 0.02 * size, `axis ${k}: the prefix's mean is off`);
  }
  // orbit with the mouse: fewer points while moving, all once still. The feature lines of the
  // legend test are hidden first: thousands of fat line segments make a software-rendered frame
  // longer than the stillness delay, so each of these spaced-out moves would look like a stop.
  if (await page.locator('#features-show').count()) {
    await reveal(page, '#features-show');
    await page.locator('#features-show').uncheck();
  }
  await page.evaluate(() => (window.cloudcurves.viewer.lod.fixed = 10000));
  const b = await canvasBox();
  const x = b.x + b.width * 0.1, y = b.y + b.height * 0.15;
  await page.mouse.move(x, y);
  await page.mouse.down();
  const during = [];
  for (let i = 1; i <= 8; ++i) {
    await page.mouse.move(x + 15 * i, y);
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    during.push(await page.evaluate(() => window.cloudcurves.viewer.drawn));
  }
  await shot('view-10-moving-lod.png');
  await page.mouse.up();
  await page.waitForFunction((n) => window.cloudcurves.viewer.drawn === n, total, { timeout: 30000 });
  console.log(`drawn while orbiting: ${during.join(', ')}; still: ${total}`);
  assert.ok(during.some((d) => d === 10000), `never drew the 10000-point prefix while moving: ${during}`);
  await page.evaluate(() => (window.cloudcurves.viewer.lod.fixed = 0));
  // the orbit's damping has settled: the camera has not moved for a second
  await page.waitForFunction(() => performance.now() - window.cloudcurves.viewer.lod.lastMove > 1000, null, { timeout: 30000 });
  // a vertex drag moves no camera: the points' offscreen image is reused, only the curves redraw
  const c = await get(`/api/curves/${second.id}`);
  const li = page.locator(`#curve-list li[data-id="${second.id}"]`);
  await reveal(page, "#curve-list");
  await li.click();
  const s = await page.evaluate((w) => window.cloudcurves.screenOf(w), c.handles[1]);
  const passes0 = await page.evaluate(() => [window.cloudcurves.viewer.pointPasses, window.cloudcurves.viewer.frames]);
  await page.mouse.move(b.x + s[0], b.y + s[1]);
  await page.mouse.down();
  for (let i = 1; i <= 6; ++i) await page.mouse.move(b.x + s[0], b.y + s[1] + 4 * i);
  await page.mouse.up();
  await idle();
  const passes1 = await page.evaluate(() => [window.cloudcurves.viewer.pointPasses, window.cloudcurves.viewer.frames]);
  const moved = await get(`/api/curves/${second.id}`);
  assert.notDeepEqual(moved.handles[1], c.handles[1], 'the vertex did not move');
  assert.ok(passes1[1] > passes0[1], 'no frame drawn during the drag');
  assert.equal(passes1[0], passes0[0], 'the points were redrawn during a vertex drag');
});
