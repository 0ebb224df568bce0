// Snapping a new or dragged vertex to what a designer connects to: another curve's end vertex
// (the vertex takes that vertex's ray, so both project to the same cloud point exactly) or a
// feature line point (the camera ray through it). Within `radius` CSS pixels; Alt disables it
// (main.js). A ring shows the target while the pointer is near one.
import * as THREE from 'three';

export const SNAP_RADIUS_PX = 10;

// The nearest target to the pixel (x, y), or null: {point (world), ray: {p, n} (world) or null
// for the camera's ray through the point, kind: 'end' | 'feature', curveId?}.
// curves: the page's curves; `skip(curve, index)` leaves vertices out (the dragged one).
export function findSnap(viewer, curves, x, y, skip = () => false, radius = SNAP_RADIUS_PX) {
  let best = null, bestD = radius * radius;
  const consider = (point, make) => {
    const s = point && viewer.screenOf(point);
    if (!s) return;
    const d = (s[0] - x) ** 2 + (s[1] - y) ** 2;
    if (d <= bestD) {
      bestD = d;
      best = make();
    }
  };
  for (const c of curves) {
    if (c.hidden || c.removed) continue;
    const n = c.vertices.length;
    for (const i of n > 1 ? [0, n - 1] : n === 1 ? [0] : []) {
      if (skip(c, i) || !c.hits[i]) continue;
      consider(c.hits[i], () => ({
        point: c.hits[i].slice(), kind: 'end', curveId: c.id,
        ray: { p: c.vertices[i].slice(), n: c.directions[i].slice() },
      }));
    }
  }
  for (const line of viewer.featureLines || [])
    for (const p of line.points) consider(p, () => ({ point: p.slice(), kind: 'feature', ray: null }));
  return best;
}

// The camera's ray through a world point: from the camera's position, unit direction.
export function cameraRayThrough(viewer, point) {
  const o = viewer.origin;
  const c = viewer.camera.position;
  const p = [c.x + o[0], c.y + o[1], c.z + o[2]];
  const d = point.map((v, k) => v - p[k]);
  const len = Math.hypot(...d);
  return { p, n: d.map((v) => v / len) };
}

function ringTexture() {
  const c = document.createElement('canvas');
  c.width = c.height = 64;
  const g = c.getContext('2d');
  g.beginPath();
  g.arc(32, 32, 24, 0, 2 * Math.PI);
  g.lineWidth = 8;
  g.strokeStyle = '#ffffff';
  g.stroke();
  g.beginPath();
  g.arc(32, 32, 24, 0, 2 * Math.PI);
  g.lineWidth = 3;
  g.strokeStyle = '#00d0ff';
  g.stroke();
  const t = new THREE.CanvasTexture(c);
  t.colorSpace = THREE.SRGBColorSpace;
  return t;
}

let cue = null;

// Shows the ring at `point` (world), or hides it (null).
export function showSnapCue(viewer, point) {
  if (!cue) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(3), 3));
    const m = new THREE.PointsMaterial({ size: 26, sizeAttenuation: false, map: ringTexture(), transparent: true,
      alphaTest: 0.2, depthTest: false });
    cue = new THREE.Points(g, m);
    cue.renderOrder = 4;
    cue.visible = false;
    viewer.scene.add(cue);
  }
  const shown = Boolean(point);
  if (shown) {
    const v = viewer.local(point);
    cue.geometry.attributes.position.array.set([v.x, v.y, v.z]);
    cue.geometry.attributes.position.needsUpdate = true;
    cue.geometry.computeBoundingSphere();
  }
  if (shown || cue.visible) viewer.needsRender = true;
  cue.visible = shown;
  document.body.dataset.snap = shown ? 'on' : '';
}
