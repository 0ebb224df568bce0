// Shift+click on the selected curve inserts a vertex there: between the design vertices whose
// stretch of the drawn curve holds the clicked spot (the handles are matched to their nearest
// drawn points, so this follows the curve, not the chords between the vertices).

// Squared distance from (x, y) to the screen segment a-b, and where along it (0..1).
function toSegment(a, b, x, y) {
  const dx = b[0] - a[0], dy = b[1] - a[1];
  const len2 = dx * dx + dy * dy;
  const t = len2 > 0 ? Math.max(0, Math.min(1, ((x - a[0]) * dx + (y - a[1]) * dy) / len2)) : 0;
  return { d2: (a[0] + t * dx - x) ** 2 + (a[1] + t * dy - y) ** 2, t };
}

// The index the new vertex takes in curve c, or -1 when (x, y) is farther than `radius` CSS
// pixels from the drawn curve. screenOf: world point -> [x, y] or null.
export function insertionIndex(c, screenOf, x, y, radius = 10) {
  const pts = c.points || [];
  const n = c.vertices.length;
  if (pts.length < 2 || n < 2) return -1;
  const screen = pts.map(screenOf);
  let best = null;
  for (let k = 0; k + 1 < pts.length; ++k) {
    if (!screen[k] || !screen[k + 1]) continue;
    const s = toSegment(screen[k], screen[k + 1], x, y);
    if (!best || s.d2 < best.d2) best = { d2: s.d2, at: k + s.t };
  }
  if (!best || best.d2 > radius * radius) return -1;
  // Each handle's place along the drawn curve (its nearest drawn point).
  let index = 0, last = -Infinity;
  for (let i = 0; i < n; ++i) {
    const h = c.hits[i];
    let place = last;
    if (h) {
      let bd = Infinity;
      for (let k = 0; k < pts.length - (c.closed ? 1 : 0); ++k) {
        const d = (pts[k][0] - h[0]) ** 2 + (pts[k][1] - h[1]) ** 2 + (pts[k][2] - h[2]) ** 2;
        if (d < bd) {
          bd = d;
          place = k;
        }
      }
    }
    last = Math.max(last, place);
    if (last <= best.at) index = i + 1;
  }
  return Math.max(1, Math.min(c.closed ? n : n - 1, index));
}
