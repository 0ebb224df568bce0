// The 3D view: the cloud as THREE.Points, curves as fat lines, design vertices as screen-sized
// handles, feature lines; orbit/pan/zoom; camera rays for clicks (method.md A.4).
//
// Frames: the server's point buffer is in the cloud's local frame (world = origin + local, float32)
// and the scene is drawn in it; every API call is in world coordinates. viewMatrixWorld() gives the
// view matrix of the world frame, so the server's camera_ray() returns world rays.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { Line2 } from 'three/examples/jsm/lines/Line2.js';
import { LineGeometry } from 'three/examples/jsm/lines/LineGeometry.js';
import { LineMaterial } from 'three/examples/jsm/lines/LineMaterial.js';
import { LineSegments2 } from 'three/examples/jsm/lines/LineSegments2.js';
import { LineSegmentsGeometry } from 'three/examples/jsm/lines/LineSegmentsGeometry.js';

export const CURVE_COLOURS = ['#ff4d4d', '#4da3ff', '#46d36b', '#c77dff', '#ffa53d', '#ffe14d', '#3de0e0', '#ff7ad9'];

function circleTexture() {
  const c = document.createElement('canvas');
  c.width = c.height = 64;
  const g = c.getContext('2d');
  g.beginPath();
  g.arc(32, 32, 26, 0, 2 * Math.PI);
  g.fillStyle = '#fff';
  g.fill();
  g.lineWidth = 7;
  g.strokeStyle = '#111';
  g.stroke();
  const t = new THREE.CanvasTexture(c);
  t.colorSpace = THREE.SRGBColorSpace;
  return t;
}

// Colour maps: t in [0, 1].
function heightColour(t, out) {
  // a perceptual blue -> teal -> yellow ramp (viridis-like), brightened for a dark background
  const stops = [[0.27, 0.2, 0.55], [0.2, 0.45, 0.62], [0.16, 0.65, 0.55], [0.45, 0.8, 0.35], [0.98, 0.9, 0.3]];
  const x = Math.min(0.9999, Math.max(0, t)) * (stops.length - 1);
  const i = Math.floor(x), f = x - i;
  for (let k = 0; k < 3; ++k) out[k] = stops[i][k] * (1 - f) + stops[i + 1][k] * f;
  return out;
}

function divergingColour(t, out) {
  // t in [-1, 1]: blue (valley) -> grey -> red (ridge)
  const a = Math.min(1, Math.abs(t));
  const grey = [0.72, 0.72, 0.72], end = t < 0 ? [0.2, 0.45, 0.95] : [0.95, 0.3, 0.2];
  for (let k = 0; k < 3; ++k) out[k] = grey[k] * (1 - a) + end[k] * a;
  return out;
}

function percentile(sorted, q) {
  if (sorted.length === 0) return 0;
  return sorted[Math.min(sorted.length - 1, Math.max(0, Math.floor(q * (sorted.length - 1))))];
}

export class Viewer {
  constructor(canvas) {
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: false });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(0x1d2025);
    this.scene = new THREE.Scene();
    this.scene.fog = new THREE.Fog(0x1d2025, 1, 1000);  // depth cue: far points darken
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.1, 1000);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.enableDamping = true;
    this.controls.dampingFactor = 0.15;
    this.controls.screenSpacePanning = true;
    this.origin = [0, 0, 0];
    this.points = null;
    this.curveObjects = new Map();  // id -> {line, handles}
    this.featureObject = null;
    this.handleTexture = circleTexture();
    this.lineMaterials = new Set();
    this.needsRender = true;
    this.controls.addEventListener('change', () => (this.needsRender = true));
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
    const loop = () => {
      this.controls.update();
      if (this.needsRender) {
        this.updateFog();
        this.needsRender = false;
        this.renderer.render(this.scene, this.camera);
        this.frames = (this.frames || 0) + 1;
      }
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  // Fog from the near side of the cloud's bounding sphere to a little past its far side.
  updateFog() {
    if (!this.points) return;
    const s = this.points.geometry.boundingSphere;
    const d = this.camera.position.distanceTo(s.center);
    this.scene.fog.near = Math.max(0, d - s.radius * 0.6);
    this.scene.fog.far = d + s.radius * 3.5;
  }

  resize() {
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
    if (w === 0 || h === 0) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    for (const m of this.lineMaterials) m.resolution.set(w, h);
    this.needsRender = true;
  }

  // positions: Float32Array of local xyz. info: /api/info.
  setCloud(positions, info) {
    this.info = info;
    this.origin = info.origin;
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    const colours = new Uint8Array(positions.length);
    geometry.setAttribute('color', new THREE.BufferAttribute(colours, 3, true));
    geometry.computeBoundingBox();
    geometry.computeBoundingSphere();
    this.spacing = info.spacing > 0 ? info.spacing : geometry.boundingSphere.radius / 300;
    this.material = new THREE.PointsMaterial({ size: this.spacing, sizeAttenuation: true, vertexColors: true, fog: true });
    if (this.points) this.scene.remove(this.points);
    this.points = new THREE.Points(geometry, this.material);
    this.scene.add(this.points);
    this.setPointSize(2.6);
    this.colourByHeight();
    this.fit();
  }

  // Point diameter: factor x the mean spacing in world units, grown by sqrt(total / shown) when
  // the buffer was decimated so the surface still looks closed. (three.js scales attenuated points
  // by half the viewport height over depth, which lacks the 1 / tan(fov / 2) of the perspective.)
  setPointSize(factor) {
    if (!this.material) return;
    this.pointFactor = factor;
    const shown = this.points.geometry.attributes.position.count;
    const thin = Math.sqrt(Math.max(1, this.info.points / shown));
    this.material.size = this.spacing * factor * thin / Math.tan(THREE.MathUtils.degToRad(this.camera.fov / 2));
    this.needsRender = true;
  }

  colourByHeight(axis = 2) {
    const pos = this.points.geometry.attributes.position.array;
    const col = this.points.geometry.attributes.color;
    const box = this.points.geometry.boundingBox;
    const lo = box.min.getComponent(axis), span = Math.max(1e-12, box.max.getComponent(axis) - lo);
    const c = [0, 0, 0];
    for (let i = 0, n = pos.length / 3; i < n; ++i) {
      heightColour((pos[3 * i + axis] - lo) / span, c);
      col.array[3 * i] = c[0] * 255;
      col.array[3 * i + 1] = c[1] * 255;
      col.array[3 * i + 2] = c[2] * 255;
    }
    col.needsUpdate = true;
    this.needsRender = true;
  }

  // values: Float32Array, one per shown point. Signed fields (curvature) use a diverging map
  // centred on 0; others the height ramp; both over the 2nd-98th percentiles.
  colourByField(values) {
    const col = this.points.geometry.attributes.color;
    const finite = Array.from(values).filter(Number.isFinite).sort((a, b) => a - b);
    const lo = percentile(finite, 0.02), hi = percentile(finite, 0.98);
    const signed = lo < 0 && hi > 0;
    const scale = signed ? Math.max(-lo, hi) || 1 : Math.max(1e-12, hi - lo);
    const c = [0, 0, 0];
    for (let i = 0; i < values.length; ++i) {
      const v = values[i];
      if (!Number.isFinite(v)) c[0] = c[1] = c[2] = 0.3;
      else if (signed) divergingColour(v / scale, c);
      else heightColour((v - lo) / scale, c);
      col.array[3 * i] = c[0] * 255;
      col.array[3 * i + 1] = c[1] * 255;
      col.array[3 * i + 2] = c[2] * 255;
    }
    col.needsUpdate = true;
    this.needsRender = true;
  }

  colourByRgb(rgb) {
    const col = this.points.geometry.attributes.color;
    col.array.set(rgb);
    col.needsUpdate = true;
    this.needsRender = true;
  }

  // Looks at the whole cloud from the front-left and a little above (z up).
  fit() {
    const sphere = this.points.geometry.boundingSphere;
    const r = sphere.radius || 1;
    const dist = r / Math.sin(THREE.MathUtils.degToRad(this.camera.fov / 2)) * 0.85;
    const dir = new THREE.Vector3(0.25, -1, 0.45).normalize();
    this.camera.near = r / 100;
    this.camera.far = r * 100;
    this.camera.position.copy(sphere.center).addScaledVector(dir, dist);
    this.controls.target.copy(sphere.center);
    this.camera.updateProjectionMatrix();
    this.controls.update();
    this.needsRender = true;
  }

  local(p) {
    return new THREE.Vector3(p[0] - this.origin[0], p[1] - this.origin[1], p[2] - this.origin[2]);
  }

  // The camera for /api/project: the world frame's view matrix, the projection and the viewport in
  // CSS pixels (the same pixels as pointer events' offsetX/offsetY).
  cameraJson() {
    this.camera.updateMatrixWorld();
    const toLocal = new THREE.Matrix4().makeTranslation(-this.origin[0], -this.origin[1], -this.origin[2]);
    const view = this.camera.matrixWorldInverse.clone().multiply(toLocal);
    return {
      view: Array.from(view.elements),
      projection: Array.from(this.camera.projectionMatrix.elements),
      viewport: [0, 0, this.canvas.clientWidth, this.canvas.clientHeight],
    };
  }

  // Pixel (CSS, top-left) of a world point, or null behind the camera.
  screenOf(p) {
    const v = this.local(p).project(this.camera);
    if (v.z > 1 || v.z < -1) return null;
    return [(v.x + 1) / 2 * this.canvas.clientWidth, (1 - v.y) / 2 * this.canvas.clientHeight];
  }

  lineMaterial(colour, width, dashed = false) {
    const m = new LineMaterial({ color: colour, linewidth: width, worldUnits: false, dashed, depthTest: true });
    m.resolution.set(this.canvas.clientWidth, this.canvas.clientHeight);
    this.lineMaterials.add(m);
    return m;
  }

  // curve: {id, colour, points (world), hits (world or null per vertex)}; active: show handles.
  setCurve(curve, active, selectedVertex) {
    let obj = this.curveObjects.get(curve.id);
    if (!obj) {
      obj = { line: null, xray: null, handles: null };
      this.curveObjects.set(curve.id, obj);
    }
    for (const o of [obj.line, obj.xray]) if (o) {
      this.scene.remove(o);
      if (o !== obj.xray) o.geometry.dispose();
      this.lineMaterials.delete(o.material);
      o.material.dispose();
    }
    obj.line = obj.xray = null;
    if (curve.points && curve.points.length >= 2) {
      const flat = [];
      for (const p of curve.points) {
        const v = this.local(p);
        flat.push(v.x, v.y, v.z);
      }
      const g = new LineGeometry();
      g.setPositions(flat);
      obj.line = new Line2(g, this.lineMaterial(curve.colour, active ? 3.5 : 2.5));
      obj.line.renderOrder = 2;
      this.scene.add(obj.line);
      // The parts behind or under the points (a chord of a convex surface at high gamma) stay
      // visible, faintly.
      const xm = this.lineMaterial(curve.colour, active ? 2 : 1.5);
      xm.depthTest = false;
      xm.transparent = true;
      xm.opacity = 0.35;
      obj.xray = new Line2(g, xm);
      obj.xray.renderOrder = 1;
      this.scene.add(obj.xray);
    }
    if (obj.handles) {
      this.scene.remove(obj.handles);
      obj.handles.geometry.dispose();
      obj.handles = null;
    }
    const hits = (curve.hits || []).map((h, i) => [h, i]).filter(([h]) => h);
    if (active && hits.length) {
      const pos = new Float32Array(hits.length * 3), col = new Float32Array(hits.length * 3);
      const base = new THREE.Color(curve.colour), sel = new THREE.Color('#ffffff');
      hits.forEach(([h, i], k) => {
        const v = this.local(h);
        pos.set([v.x, v.y, v.z], 3 * k);
        const c = i === selectedVertex ? sel : base;
        col.set([c.r, c.g, c.b], 3 * k);
      });
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
      g.setAttribute('color', new THREE.BufferAttribute(col, 3));
      const m = new THREE.PointsMaterial({ size: 15, sizeAttenuation: false, map: this.handleTexture, vertexColors: true,
        transparent: true, alphaTest: 0.3, depthTest: false });
      obj.handles = new THREE.Points(g, m);
      obj.handles.renderOrder = 3;
      this.scene.add(obj.handles);
    }
    this.needsRender = true;
  }

  removeCurve(id) {
    const obj = this.curveObjects.get(id);
    if (!obj) return;
    for (const o of [obj.line, obj.xray, obj.handles]) if (o) {
      this.scene.remove(o);
      if (o !== obj.xray) o.geometry.dispose();  // the x-ray line shares the line's geometry
      this.lineMaterials.delete(o.material);
      o.material.dispose();
    }
    this.curveObjects.delete(id);
    this.needsRender = true;
  }

  // lines: [{kind: 'ridge'|'valley', points: [[x, y, z] world]}] or null.
  setFeatureLines(lines) {
    this.featureLines = lines || [];  // snap.js snaps vertices to their points
    if (this.featureObject) {
      for (const o of this.featureObject) {
        this.scene.remove(o);
        o.geometry.dispose();
        this.lineMaterials.delete(o.material);
        o.material.dispose();
      }
      this.featureObject = null;
    }
    if (!lines || lines.length === 0) {
      this.needsRender = true;
      return;
    }
    this.featureObject = [];
    for (const [kind, colour] of [['ridge', '#1f5cff'], ['valley', '#e0302a']]) {  // as the analysis drawing
      const flat = [];
      for (const l of lines) {
        if (l.kind !== kind) continue;
        for (let i = 1; i < l.points.length; ++i) {
          const a = this.local(l.points[i - 1]), b = this.local(l.points[i]);
          flat.push(a.x, a.y, a.z, b.x, b.y, b.z);
        }
      }
      if (flat.length === 0) continue;
      const g = new LineSegmentsGeometry();
      g.setPositions(flat);
      const o = new LineSegments2(g, this.lineMaterial(colour, 2));
      o.renderOrder = 1;
      this.scene.add(o);
      this.featureObject.push(o);
    }
    this.needsRender = true;
  }

  // Index of the handle (in `hits`) within `radius` CSS pixels of (x, y), nearest first, or -1.
  pickHandle(hits, x, y, radius = 10) {
    let best = -1, bestD = radius * radius;
    (hits || []).forEach((h, i) => {
      if (!h) return;
      const s = this.screenOf(h);
      if (!s) return;
      const d = (s[0] - x) ** 2 + (s[1] - y) ** 2;
      if (d <= bestD) {
        bestD = d;
        best = i;
      }
    });
    return best;
  }
}
