// The 3D view: the cloud as THREE.Points shaded by eye-dome lighting (edl.js) with a level of detail
// while the view moves (lod.js), curves as fat lines with a dark halo, design vertices as
// screen-sized handles, feature lines; orbit/pan/zoom; camera rays for clicks (method.md A.4).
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
import { BACKGROUND, RIDGE, VALLEY, CURVE_PALETTE, heightColour, divergingColour, clayColour } from './colours.js';
import { EdlPass } from './edl.js';
import { LevelOfDetail } from './lod.js';

export const CURVE_COLOURS = CURVE_PALETTE;
const HALO = '#101214';

// A fixed pseudo-random permutation of 0..n-1 (mulberry32, Fisher-Yates): the same cloud is
// shuffled the same way on every load.
function shuffledOrder(n, seed = 12345) {
  const perm = new Uint32Array(n);
  for (let i = 0; i < n; ++i) perm[i] = i;
  let a = seed >>> 0;
  const random = () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = Math.imul(a ^ (a >>> 15), 1 | a);
    t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
  for (let i = n - 1; i > 0; --i) {
    const j = Math.floor(random() * (i + 1));
    const t = perm[i];
    perm[i] = perm[j];
    perm[j] = t;
  }
  return perm;
}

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

function percentile(sorted, q) {
  if (sorted.length === 0) return 0;
  return sorted[Math.min(sorted.length - 1, Math.max(0, Math.floor(q * (sorted.length - 1))))];
}

export class Viewer {
  constructor(canvas) {
    this.canvas = canvas;
    // &aa=0 in the page's address: no multisampling (cheaper under a software renderer)
    const antialias = new URLSearchParams(location.search).get('aa') !== '0';
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias, preserveDrawingBuffer: false });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(BACKGROUND);
    this.renderer.autoClear = false;
    // Two scenes: the points (drawn offscreen and shaded by the EDL pass) and everything drawn over
    // them (curves, handles, feature lines), which is `scene` for whoever adds objects.
    this.pointScene = new THREE.Scene();
    this.scene = new THREE.Scene();
    this.scene.fog = this.pointScene.fog = new THREE.Fog(BACKGROUND, 1, 1000);  // depth cue: far points darken
    this.edl = new EdlPass(BACKGROUND);
    this.shading = { enabled: true, strength: 1 };  // eye-dome lighting; strength 0 is flat
    this.lod = new LevelOfDetail();
    this.drawn = 0;        // points drawn in the last frame
    this.pointPasses = 0;  // frames that redrew the points (the others reuse the offscreen image)
    this.shadePasses = 0;  // frames that ran the EDL pass
    this.onLegend = () => {};
    this.legend = { kind: 'none' };
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.1, 1000);
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, canvas);
    // no damping: the view stops with the pointer (a damped tail lasts a number of frames, which
    // under a slow renderer keeps the level of detail on for seconds)
    this.controls.enableDamping = false;
    this.controls.screenSpacePanning = true;
    this.origin = [0, 0, 0];
    this.points = null;
    this.curveObjects = new Map();  // id -> {lines: [halo, line, x-ray], handles}
    this.featureObject = null;
    this.handleTexture = circleTexture();
    this.lineMaterials = new Set();
    this.needsRender = true;
    this.controls.addEventListener('change', () => {
      this.lod.moved();
      this.needsRender = true;
    });
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
    const loop = () => {
      this.controls.update();
      // the first still frame after a moving one draws every point again
      if (this.points && this.drawn < this.totalPoints() && !this.lod.moving()) this.needsRender = true;
      if (this.needsRender) this.renderNow();
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  totalPoints() {
    return this.points ? this.points.geometry.attributes.position.count : 0;
  }

  // One frame: the points offscreen when anything they depend on changed, the EDL composite, then
  // the overlays. Synchronous, so a test or the benchmark can call it and read the pixels back.
  renderNow(now = performance.now()) {
    this.needsRender = false;
    this.updateFog();
    const total = this.totalPoints(), moving = this.lod.moving(now);
    const drawn = this.lod.count(total, now);
    // a prefix while moving is drawn at half resolution too (a quarter of the pixels to fill)
    const low = drawn < total && this.lod.halfResolution;
    if (this.points) {
      this.points.geometry.setDrawRange(0, drawn);
      // fewer points drawn larger, so the surface stays closed (area per point x total / drawn)
      this.material.size = this.baseSize * Math.sqrt(total / Math.max(1, drawn)) * (low ? 0.5 : 1);
    }
    const key = this.pointsKey(drawn);
    if (key !== this.lastPointsKey) {
      this.edl.renderPoints(this.renderer, this.pointScene, this.camera, low);
      this.lastPointsKey = key;
      this.pointPasses++;
    }
    // eye-dome lighting once the view is still (while it moves, the flat image: the shading pass
    // reads 8 depths a pixel), and again only when the points' image or the strength changed
    const strength = this.shading.enabled ? this.shading.strength : 0;
    const flat = moving && drawn < total || strength === 0;
    const shadedKey = `${key}|${strength}`;
    if (!flat && shadedKey !== this.lastShadedKey) {
      this.edl.shade(this.renderer, this.camera, strength);
      this.lastShadedKey = shadedKey;
      this.shadePasses++;
    }
    const diameter = this.points ? this.material.size * (low ? 2 : 1) * Math.tan(THREE.MathUtils.degToRad(this.camera.fov / 2)) : 0;
    this.edl.copy(this.renderer, this.camera, { flat, low, depthOffset: Math.max(1.5 * diameter, 3 * (this.spacing || 0)) });
    this.renderer.render(this.scene, this.camera);
    this.drawn = drawn;
    this.frames = (this.frames || 0) + 1;
    this.lod.frameDone(drawn, total, moving && drawn < total, now);
  }

  // What the offscreen image of the points depends on; the same key means it can be reused (a
  // vertex drag redraws only the curves). The camera counts as moved by more than rounding: the
  // controls' update() recomputes the position every frame and may change its last bits.
  pointsKey(drawn) {
    if (!this.points) return '';
    const g = this.points.geometry;
    const camera = [...this.camera.matrixWorld.elements, ...this.camera.projectionMatrix.elements];
    const same = this.lastCamera && camera.every((v, i) => Math.abs(v - this.lastCamera[i]) <= 1e-9 * (1 + Math.abs(v)));
    if (!same) {
      this.lastCamera = camera;
      this.cameraVersion = (this.cameraVersion || 0) + 1;
    }
    return [this.cameraVersion, drawn,
      g.attributes.position.version, g.attributes.color.version, this.material.size, this.material.version, this.lod.halfResolution,
      this.edl.target.width, this.edl.target.height].join(',');  // the fog follows the camera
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
    const size = this.renderer.getDrawingBufferSize(new THREE.Vector2());
    this.edl.setSize(size.x, size.y);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    for (const m of this.lineMaterials) m.resolution.set(w, h);
    this.needsRender = true;
  }

  // positions: Float32Array of local xyz in the server's order. info: /api/info. The points are kept
  // in a shuffled order (`order`: buffer index of each drawn point) so that any prefix is an even
  // subsample for the level of detail; colours and fields are permuted alike.
  setCloud(serverPositions, info) {
    this.info = info;
    this.origin = info.origin;
    const n = serverPositions.length / 3;
    this.order = shuffledOrder(n);
    const positions = new Float32Array(serverPositions.length);
    for (let i = 0; i < n; ++i) {
      const j = 3 * this.order[i];
      positions[3 * i] = serverPositions[j];
      positions[3 * i + 1] = serverPositions[j + 1];
      positions[3 * i + 2] = serverPositions[j + 2];
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
    const colours = new Uint8Array(positions.length);
    geometry.setAttribute('color', new THREE.BufferAttribute(colours, 3, true));
    geometry.computeBoundingBox();
    geometry.computeBoundingSphere();
    this.spacing = info.spacing > 0 ? info.spacing : geometry.boundingSphere.radius / 300;
    this.material = new THREE.PointsMaterial({ size: this.spacing, sizeAttenuation: true, vertexColors: true, fog: true });
    if (this.points) {
      this.pointScene.remove(this.points);
      this.points.geometry.dispose();
    }
    this.points = new THREE.Points(geometry, this.material);
    this.points.frustumCulled = false;
    this.pointScene.add(this.points);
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
    this.baseSize = this.spacing * factor * thin / Math.tan(THREE.MathUtils.degToRad(this.camera.fov / 2));
    this.material.size = this.baseSize;
    this.needsRender = true;
  }

  setLegend(legend) {
    this.legend = legend;
    this.onLegend(legend);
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
    const o = this.origin[axis];
    this.setLegend({ kind: 'sequential', name: `height ${'xyz'[axis]}`, lo: lo + o, hi: lo + span + o,
      map: (v) => heightColour((v - lo - o) / span) });
  }

  // One colour for every point: the shading alone shows the surface (a clay model).
  colourByClay() {
    const col = this.points.geometry.attributes.color;
    const c = clayColour().map((v) => v * 255);
    for (let i = 0; i < col.count; ++i) col.array.set(c, 3 * i);
    col.needsUpdate = true;
    this.needsRender = true;
    this.setLegend({ kind: 'none' });
  }

  // values: Float32Array, one per shown point in the server's order. Signed fields (curvature) use
  // a diverging map centred on 0 over +-max(|2nd|, 98th percentile); others the height ramp over
  // the 2nd-98th percentiles.
  colourByField(values, name = 'field') {
    const col = this.points.geometry.attributes.color;
    const finite = Array.from(values).filter(Number.isFinite).sort((a, b) => a - b);
    const lo = percentile(finite, 0.02), hi = percentile(finite, 0.98);
    const signed = lo < 0 && hi > 0;
    const scale = signed ? Math.max(-lo, hi) || 1 : Math.max(1e-12, hi - lo);
    const c = [0, 0, 0];
    for (let i = 0; i < this.order.length; ++i) {
      const v = values[this.order[i]];
      if (!Number.isFinite(v)) c[0] = c[1] = c[2] = 0.3;
      else if (signed) divergingColour(v / scale, c);
      else heightColour((v - lo) / scale, c);
      col.array[3 * i] = c[0] * 255;
      col.array[3 * i + 1] = c[1] * 255;
      col.array[3 * i + 2] = c[2] * 255;
    }
    col.needsUpdate = true;
    this.needsRender = true;
    this.setLegend(signed
      ? { kind: 'diverging', name, lo: -scale, hi: scale, map: (v) => divergingColour(v / scale) }
      : { kind: 'sequential', name, lo, hi: lo + scale, map: (v) => heightColour((v - lo) / scale) });
  }

  // rgb: Uint8Array, three per shown point in the server's order.
  colourByRgb(rgb) {
    const col = this.points.geometry.attributes.color;
    for (let i = 0; i < this.order.length; ++i) {
      const j = 3 * this.order[i];
      col.array[3 * i] = rgb[j];
      col.array[3 * i + 1] = rgb[j + 1];
      col.array[3 * i + 2] = rgb[j + 2];
    }
    col.needsUpdate = true;
    this.needsRender = true;
    this.setLegend({ kind: 'none' });
  }

  // Looks at the whole cloud from the front-left and a little above (z up).
  fit() {
    const sphere = this.points.geometry.boundingSphere;
    const r = sphere.radius || 1;
    // The narrower of the two half-angles: a portrait view (a tablet held upright) is narrower
    // across than up and down.
    const halfUp = THREE.MathUtils.degToRad(this.camera.fov / 2);
    const halfAcross = Math.atan(Math.tan(halfUp) * this.camera.aspect);
    const dist = r / Math.sin(Math.min(halfUp, halfAcross)) * 0.85;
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

  // Removes a line object (its material, and its geometry unless shared) from the overlay scene.
  dropLine(o, disposeGeometry = true) {
    if (!o) return;
    this.scene.remove(o);
    if (disposeGeometry) o.geometry.dispose();
    this.lineMaterials.delete(o.material);
    o.material.dispose();
  }

  // A polyline drawn so that it reads on any colour map: a dark halo under the coloured line, both
  // depth-tested against the points' pushed-back depth (edl.js: a curve on the surface stays whole),
  // and a faint copy without depth test for the parts behind the surface. Returns the objects,
  // sharing one geometry. `segments`: flat pairs (LineSegments2) instead of a strip (Line2).
  addLine(flat, colour, width, { segments = false, xray = true, order = 2 } = {}) {
    const g = segments ? new LineSegmentsGeometry() : new LineGeometry();
    g.setPositions(flat);
    const Kind = segments ? LineSegments2 : Line2;
    // opaque, so that it is drawn before the line (three draws transparent objects last)
    const halo = new Kind(g, this.lineMaterial(HALO, width + 3));
    halo.material.depthWrite = false;
    halo.renderOrder = order;
    const line = new Kind(g, this.lineMaterial(colour, width));
    line.renderOrder = order + 0.5;
    const objects = [halo, line];
    if (xray) {
      const xm = this.lineMaterial(colour, Math.max(1, width - 1.5));
      xm.depthTest = false;
      xm.depthWrite = false;
      xm.transparent = true;
      xm.opacity = 0.35;
      const x = new Kind(g, xm);
      x.renderOrder = order - 1;
      objects.push(x);
    }
    for (const o of objects) this.scene.add(o);
    return objects;
  }

  // curve: {id, colour, points (world), hits (world or null per vertex)}; active: show handles.
  // Inactive curves keep their colour and halo, a little thinner.
  setCurve(curve, active, selectedVertex) {
    let obj = this.curveObjects.get(curve.id);
    if (!obj) {
      obj = { lines: [], handles: null };
      this.curveObjects.set(curve.id, obj);
    }
    obj.lines.forEach((o, k) => this.dropLine(o, k === 0));
    obj.lines = [];
    if (curve.points && curve.points.length >= 2) {
      const flat = [];
      for (const p of curve.points) {
        const v = this.local(p);
        flat.push(v.x, v.y, v.z);
      }
      obj.lines = this.addLine(flat, curve.colour, active ? 4 : 3);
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
    obj.lines.forEach((o, k) => this.dropLine(o, k === 0));  // the lines share one geometry
    if (obj.handles) {
      this.scene.remove(obj.handles);
      obj.handles.geometry.dispose();
      obj.handles.material.dispose();
    }
    this.curveObjects.delete(id);
    this.needsRender = true;
  }

  // lines: [{kind: 'ridge'|'valley', points: [[x, y, z] world]}] or null.
  setFeatureLines(lines) {
    this.featureLines = lines || [];  // snap.js snaps vertices to their points
    if (this.featureObject) {
      for (const group of this.featureObject) group.objects.forEach((o, k) => this.dropLine(o, k === 0));
      this.featureObject = null;
    }
    if (!lines || lines.length === 0) {
      this.needsRender = true;
      return;
    }
    this.featureObject = [];
    for (const [kind, colour] of [['ridge', RIDGE], ['valley', VALLEY]]) {  // as the curvature map (colours.js)
      const flat = [];
      for (const l of lines) {
        if (l.kind !== kind) continue;
        for (let i = 1; i < l.points.length; ++i) {
          const a = this.local(l.points[i - 1]), b = this.local(l.points[i]);
          flat.push(a.x, a.y, a.z, b.x, b.y, b.z);
        }
      }
      if (flat.length === 0) continue;
      this.featureObject.push({ kind, colour, objects: this.addLine(flat, colour, 2, { segments: true, xray: false, order: 1 }) });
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
