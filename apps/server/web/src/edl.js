// Eye-dome lighting (Boucheny 2009, as CloudCompare and Potree shade clouds): the points are drawn
// into an offscreen colour + depth target, then a full-screen pass darkens each pixel by how much
// nearer its neighbours' log-depths are; no normals needed.
//
// Cost under Chromium's software renderer (SwiftShader) is in the texture reads, so the work is
// split in three: `renderPoints` (when the view or the colours change), `shade` (8 depth reads a
// pixel, into a second target, only when the points' image changed and the view is still) and
// `copy` (2 reads a pixel, every frame: the shaded image, or the flat one while the view moves).
// While the view moves the points may also be drawn at half resolution (`low`), a quarter of the
// pixels to fill.
// The copy also writes the points' depth into the screen's depth buffer, pushed back by
// `depthOffset` (world units), so that curves lying on the surface pass the depth test instead of
// being half hidden by the point sprites.
import * as THREE from 'three';

const vertexShader = /* glsl */ `
varying vec2 vUv;
void main() {
  vUv = uv;
  gl_Position = vec4(position.xy, 0.0, 1.0);
}`;

const common = /* glsl */ `
uniform sampler2D tColour;
uniform sampler2D tDepth;
uniform float near, far;
varying vec2 vUv;
const float EMPTY = 0.999999;  // the cleared depth (1.0, or a hair below it in software renderers)
const float SEE_THROUGH = 0.02;  // a log2-depth step of 1.4 %: another layer, not the same surface
const float STEP_CAP = 0.006;    // the largest step one neighbour adds (a steep slope's)
float linearDepth(float d) {
  float z = d * 2.0 - 1.0;
  return 2.0 * near * far / (far + near - z * (far - near));
}`;

// Points' colour x EDL shade into the shaded target; holes between the sprites of a randomly
// sampled surface are filled from their neighbours (3 of 4 at 1 px); alpha 0 marks the background.
const shadeShader = /* glsl */ `${common}
uniform vec2 texel;        // 1 / target size
uniform float radius;      // in pixels of the target
uniform float strength;    // 0: flat colours
void main() {
  float d = texture2D(tDepth, vUv).x;
  vec3 colour = texture2D(tColour, vUv).rgb;
  if (d >= EMPTY) {
    float n = 0.0, nearest = 1.0;
    vec3 sum = vec3(0.0);
    for (int i = 0; i < 4; ++i) {
      vec2 uv = vUv + texel * vec2(i == 0 ? 1.0 : i == 1 ? -1.0 : 0.0, i == 2 ? 1.0 : i == 3 ? -1.0 : 0.0);
      float dn = texture2D(tDepth, uv).x;
      if (dn < EMPTY) {
        n += 1.0;
        nearest = min(nearest, dn);
        sum += texture2D(tColour, uv).rgb;
      }
    }
    if (n < 3.0) {
      gl_FragColor = vec4(0.0);
      return;
    }
    d = nearest;
    colour = sum / n;
  }
  float lz = log2(linearDepth(d));
  vec2 r = radius * texel;
  // 8 neighbours on a circle; a neighbour off the cloud counts as far away (no darkening)
  float lzn[8];
  float nearer = 0.0, lzNearer = 0.0;
  vec3 colourNearer = vec3(0.0);
  for (int i = 0; i < 8; ++i) {
    float a = float(i) * 0.78539816;
    vec2 uv = vUv + r * vec2(cos(a), sin(a));
    float dn = texture2D(tDepth, uv).x;
    lzn[i] = dn < EMPTY ? log2(linearDepth(dn)) : 1e9;
    if (lz - lzn[i] > SEE_THROUGH) {
      nearer += 1.0;
      lzNearer += lzn[i];
      colourNearer += texture2D(tColour, uv).rgb;
    }
  }
  // A pixel of the far side seen through a gap in the near one (half its neighbours or more much
  // nearer) would turn black: it takes the near side's colour and depth instead.
  if (nearer >= 4.0) {
    lz = lzNearer / nearer;
    colour = colourNearer / nearer;
  }
  // each neighbour's step is capped, so that the rim of such a gap turns grey, not black
  float sum = 0.0;
  for (int i = 0; i < 8; ++i) sum += clamp(lz - lzn[i], 0.0, STEP_CAP);
  float shade = exp(-sum / 8.0 * 300.0 * strength);
  gl_FragColor = vec4(colour * shade, 1.0);
}`;

// A target's colour onto the screen with the points' depth pushed back.
const copyShader = /* glsl */ `${common}
uniform sampler2D tImage;
uniform float depthOffset; // world units added to the points' depth for the overlays' depth test
uniform vec3 background;
void main() {
  float d = texture2D(tDepth, vUv).x;
  vec4 c = texture2D(tImage, vUv);
  if (c.a < 0.5) {
    gl_FragColor = vec4(background, 1.0);  // already in the screen's (sRGB) space
    gl_FragDepth = 1.0;
    return;
  }
  gl_FragColor = vec4(c.rgb, 1.0);
  #include <colorspace_fragment>
  float zo = linearDepth(min(d, EMPTY)) + depthOffset;
  float zn = (far + near - 2.0 * near * far / zo) / (far - near);
  gl_FragDepth = clamp(zn * 0.5 + 0.5, 0.0, 1.0);
}`;

function srgbTarget(options = {}) {
  const t = new THREE.WebGLRenderTarget(1, 1, { minFilter: THREE.NearestFilter, magFilter: THREE.NearestFilter, ...options });
  // sRGB storage: 8 bits without banding in the dark parts; sampling returns linear values
  t.texture.colorSpace = THREE.SRGBColorSpace;
  return t;
}

export class EdlPass {
  constructor(background) {
    this.target = srgbTarget({ depthTexture: new THREE.DepthTexture(1, 1, THREE.UnsignedIntType) });
    this.low = srgbTarget({ depthTexture: new THREE.DepthTexture(1, 1, THREE.UnsignedIntType) });
    this.shaded = srgbTarget({ depthBuffer: false });
    const depthOf = (t) => ({ tDepth: { value: t.depthTexture }, near: { value: 0.1 }, far: { value: 1000 } });
    const depth = depthOf(this.target);
    this.shadeMaterial = new THREE.ShaderMaterial({
      vertexShader, fragmentShader: shadeShader, depthTest: false, depthWrite: false,
      uniforms: {
        ...depth, tColour: { value: this.target.texture },
        texel: { value: new THREE.Vector2(1, 1) }, radius: { value: 1.4 }, strength: { value: 1 },
      },
    });
    const copy = (image, source = this.target) => new THREE.ShaderMaterial({
      vertexShader, fragmentShader: copyShader, depthTest: true, depthWrite: true, depthFunc: THREE.AlwaysDepth,
      uniforms: {
        ...depthOf(source), tImage: { value: image }, depthOffset: { value: 0 },
        background: { value: new THREE.Color().setHex(background, THREE.LinearSRGBColorSpace) },
      },
    });
    this.copyShaded = copy(this.shaded.texture);
    this.copyFlat = copy(this.target.texture);
    this.copyLow = copy(this.low.texture, this.low);
    this.quad = new THREE.Mesh(new THREE.PlaneGeometry(2, 2), this.shadeMaterial);
    this.quad.frustumCulled = false;
    this.scene = new THREE.Scene();
    this.scene.add(this.quad);
    this.camera = new THREE.OrthographicCamera(-1, 1, 1, -1, 0, 1);
  }

  setSize(width, height) {
    this.target.setSize(width, height);
    this.low.setSize(Math.ceil(width / 2), Math.ceil(height / 2));
    this.shaded.setSize(width, height);
    this.shadeMaterial.uniforms.texel.value.set(1 / width, 1 / height);
  }

  pass(renderer, material, camera) {
    material.uniforms.near.value = camera.near;
    material.uniforms.far.value = camera.far;
    this.quad.material = material;
    renderer.render(this.scene, this.camera);
  }

  // Draws `scene` (the points) through `camera` into the offscreen target (`low`: the half
  // resolution one; three.js sizes points by the canvas, so the caller halves their size); alpha 1
  // where a point is.
  renderPoints(renderer, scene, camera, low = false) {
    renderer.setRenderTarget(low ? this.low : this.target);
    const alpha = renderer.getClearAlpha();
    renderer.setClearAlpha(0);
    renderer.clear(true, true, false);
    renderer.render(scene, camera);
    renderer.setClearAlpha(alpha);
    renderer.setRenderTarget(null);
  }

  // The EDL pass into the shaded target (from the last renderPoints).
  shade(renderer, camera, strength) {
    this.shadeMaterial.uniforms.strength.value = strength;
    renderer.setRenderTarget(this.shaded);
    this.pass(renderer, this.shadeMaterial, camera);
    renderer.setRenderTarget(null);
  }

  // Onto the screen, clearing it: the shaded image, or the flat one (`flat`, while moving; `low`:
  // the half resolution one).
  copy(renderer, camera, { flat, low = false, depthOffset }) {
    const m = low ? this.copyLow : flat ? this.copyFlat : this.copyShaded;
    m.uniforms.depthOffset.value = depthOffset;
    renderer.clear(true, true, false);
    this.pass(renderer, m, camera);
  }
}
