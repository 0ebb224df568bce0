// Mirror planes for POST /api/curves/{id}/mirror: through the cloud's bounding-box centre normal to
// X, Y or Z (a last's or a body's symmetry plane when the scan is aligned), or typed.

// info: /api/info (bbox in world coordinates). axis: 'x' | 'y' | 'z'.
export function axisPlane(info, axis) {
  const { min, max } = info.bbox;
  const point = min.map((v, k) => (v + max[k]) / 2);
  const normal = [0, 0, 0];
  normal['xyz'.indexOf(axis)] = 1;
  return { point, normal };
}

// "x, y, z" -> [x, y, z], or null when it is not three finite numbers.
export function parseVector(text) {
  const parts = String(text).split(/[\s,;]+/).filter((s) => s !== '');
  if (parts.length !== 3) return null;
  const v = parts.map(Number);
  return v.every(Number.isFinite) ? v : null;
}
