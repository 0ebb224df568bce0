// The page's one colour convention (docs/web.md, "Colours"): ridges red and valleys blue, both in
// the curvature map (convex positive: ridges are its positive end) and in the feature lines; the
// user's curves from a palette with neither red nor blue, each curve's colour derived from its id
// so that a reload or Load design gives it the same colour again.

export const BACKGROUND = 0x1d2025;
export const RIDGE = '#e8382e';   // the diverging map's positive end, the ridge lines
export const VALLEY = '#2f6bff';  // its negative end, the valley lines
const NEUTRAL = [0.72, 0.72, 0.72];
const CLAY = [0.78, 0.74, 0.68];

// Hues at least 30 degrees from the ridges' red and the valleys' blue: amber, green, magenta, cyan,
// white, lime, lavender.
export const CURVE_PALETTE = ['#ffb300', '#39d97a', '#ff4fd8', '#1fe0e0', '#f2f2f2', '#c8f03c', '#b58cff'];

function hexRgb(hex) {
  const v = parseInt(hex.slice(1), 16);
  return [(v >> 16 & 255) / 255, (v >> 8 & 255) / 255, (v & 255) / 255];
}

// The palette colour of a curve id: "curveN" takes entry N-1 (the page's own ids, so the first
// curves differ), any other id a hash of its characters.
export function curveColour(id) {
  const m = /^curve(\d+)$/.exec(String(id));
  let k;
  if (m) k = Number(m[1]) - 1;
  else {
    k = 0;
    for (const ch of String(id)) k = (k * 31 + ch.codePointAt(0)) >>> 0;
  }
  return CURVE_PALETTE[k % CURVE_PALETTE.length];
}

// Sequential map for height and unsigned fields, t in [0, 1]: a viridis-like ramp brightened for
// the dark background.
const HEIGHT_STOPS = [[0.27, 0.2, 0.55], [0.2, 0.45, 0.62], [0.16, 0.65, 0.55], [0.45, 0.8, 0.35], [0.98, 0.9, 0.3]];
export function heightColour(t, out = [0, 0, 0]) {
  const x = Math.min(0.9999, Math.max(0, t)) * (HEIGHT_STOPS.length - 1);
  const i = Math.floor(x), f = x - i;
  for (let k = 0; k < 3; ++k) out[k] = HEIGHT_STOPS[i][k] * (1 - f) + HEIGHT_STOPS[i + 1][k] * f;
  return out;
}

// Diverging map for signed fields, t in [-1, 1]: valley blue -> grey at 0 -> ridge red.
const RIDGE_RGB = hexRgb(RIDGE), VALLEY_RGB = hexRgb(VALLEY);
export function divergingColour(t, out = [0, 0, 0]) {
  const a = Math.min(1, Math.abs(t));
  const end = t < 0 ? VALLEY_RGB : RIDGE_RGB;
  for (let k = 0; k < 3; ++k) out[k] = NEUTRAL[k] * (1 - a) + end[k] * a;
  return out;
}

export function clayColour(out = [0, 0, 0]) {
  for (let k = 0; k < 3; ++k) out[k] = CLAY[k];
  return out;
}

// A CSS linear-gradient (left to right) of a map sampled at n stops, for the legend.
export function cssGradient(map, lo, hi, n = 9) {
  const stops = [];
  for (let i = 0; i < n; ++i) {
    const c = map(lo + (hi - lo) * i / (n - 1));
    stops.push(`rgb(${c.map((v) => Math.round(v * 255)).join(',')}) ${(100 * i / (n - 1)).toFixed(1)}%`);
  }
  return `linear-gradient(to right, ${stops.join(', ')})`;
}
