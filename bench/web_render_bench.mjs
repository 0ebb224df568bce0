// The page's render speed in headless Chromium (software rendering: SwiftShader, as in the browser
// tests), by hand, not in CTest: serves a sample last of N points (default 1,000,000), orbits the
// view and prints a table of ms per frame and frames per second, moving and still, with the level
// of detail on and off. docs/web.md records its figures with the machine.
//
// Usage: node bench/web_render_bench.mjs [build/bin/cloudcurves] [points] [seconds per row]
//
// moving:  the camera turns 2 degrees every animation frame, as an orbit does; frames counted over
//          the wall time (what a user sees, the compositor included).
// still:   one frame with every point after the view changed (the frame drawn when an orbit stops),
//          timed to its completion (gl.readPixels of one pixel waits for the frame).
// drag:    one frame after a curve changed and the camera did not (a vertex drag): the points'
//          offscreen image is reused, only the shading pass and the curves are drawn.
import { cpus } from 'node:os';
import { session, startSession, stopSession, clickWorld, frontPoint } from '../apps/server/web/test/harness.mjs';

const points = Number(process.argv[3]) || 1000000;
const seconds = Number(process.argv[4]) || 6;
const viewport = { width: 1280, height: 800 };

await startSession({ sample: ['last', '-n', String(points)], viewport });
const page = session.page;
try {
  for (const x of [-70, 10, 90]) await clickWorld(page, frontPoint(x, 30 + x / 10));  // a curve to draw too

  // Orbits for `ms` milliseconds, turning the camera each animation frame; returns frames and the
  // points drawn in the last one.
  const orbit = (lod, ms) => page.evaluate(({ lod, ms }) => new Promise((resolve) => {
    const v = window.cloudcurves.viewer;
    v.lod.enabled = lod;
    const t = v.controls.target, c = v.camera;
    const f0 = v.frames, t0 = performance.now();
    const drawn = [];
    const step = () => {
      const a = Math.PI / 90, x = c.position.x - t.x, y = c.position.y - t.y;
      c.position.set(t.x + x * Math.cos(a) - y * Math.sin(a), t.y + x * Math.sin(a) + y * Math.cos(a), c.position.z);
      c.lookAt(t);
      v.lod.moved();
      v.needsRender = true;
      drawn.push(v.drawn);
      if (performance.now() - t0 < ms) requestAnimationFrame(step);
      else resolve({ frames: v.frames - f0, ms: performance.now() - t0, drawn: drawn[drawn.length - 1] });
    };
    requestAnimationFrame(step);
  }), { lod, ms });

  // Times `n` synchronous frames; `turn`: the camera moves a little before each (the points are redrawn).
  const timed = (n, turn) => page.evaluate(({ n, turn }) => {
    const v = window.cloudcurves.viewer, gl = v.renderer.getContext(), px = new Uint8Array(4);
    v.lod.lastMove = -Infinity;
    const times = [];
    for (let i = 0; i < n + 1; ++i) {
      if (turn) {
        v.camera.position.z += 0.01;
        v.camera.lookAt(v.controls.target);
      } else v.needsRender = true;
      const t0 = performance.now();
      v.renderNow();
      gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
      if (i > 0) times.push(performance.now() - t0);  // the first frame warms up
    }
    return { ms: times.reduce((a, b) => a + b, 0) / times.length, drawn: v.drawn };
  }, { n, turn });

  const rows = [];
  for (const lod of [true, false]) {
    await orbit(lod, 2000);  // warm up; the level of detail adapts its budget
    const r = await orbit(lod, seconds * 1000);
    rows.push({ state: 'moving (orbit)', lod: lod ? 'on' : 'off', drawn: r.drawn, ms: r.ms / r.frames });
  }
  await page.evaluate(() => (window.cloudcurves.viewer.lod.enabled = true));
  const still = await timed(3, true);
  rows.push({ state: 'still (after a move)', lod: '-', drawn: still.drawn, ms: still.ms });
  const drag = await timed(10, false);
  rows.push({ state: 'vertex drag (view still)', lod: '-', drawn: drag.drawn, ms: drag.ms });

  const gpu = await page.evaluate(() => {
    const gl = window.cloudcurves.viewer.renderer.getContext();
    const ext = gl.getExtension('WEBGL_debug_renderer_info');
    return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
  });
  console.log(`web render bench: ${points.toLocaleString()} points, ${viewport.width}x${viewport.height}, ` +
    `${cpus().length} cores (${cpus()[0].model}), renderer: ${gpu}`);
  console.log('| state | LOD | points drawn | ms per frame | fps |');
  console.log('|---|---|---:|---:|---:|');
  for (const r of rows)
    console.log(`| ${r.state} | ${r.lod} | ${r.drawn.toLocaleString()} | ${r.ms.toFixed(0)} | ${(1000 / r.ms).toFixed(1)} |`);
} finally {
  await stopSession();
}
