// Lengths with their unit: "212.7 mm", never a bare number. The cloud's unit comes from the server
// (`serve --units`, /api/info "units"; "units" when unknown); the designer may pick another for
// display, kept in localStorage per cloud. Between two known units lengths are converted; when the
// cloud's unit is unknown, the pick only names it (a scan in unknown units is declared, not scaled).

const METRES = { mm: 0.001, cm: 0.01, m: 1, in: 0.0254, ft: 0.3048 };
export const UNIT_CHOICES = ['mm', 'cm', 'm', 'in', 'ft'];

let cloudUnit = 'units';
let shownUnit = 'units';
let storageKey = '';

const known = (u) => Object.prototype.hasOwnProperty.call(METRES, u);

// info: /api/info. Returns the unit shown.
export function initUnits(info) {
  cloudUnit = info.units && info.units !== 'unit' ? info.units : 'units';
  storageKey = `cloudcurves:units:${info.name}:${info.points}`;
  let saved = null;
  try {
    saved = localStorage.getItem(storageKey);
  } catch (e) {
    saved = null;
  }
  shownUnit = saved && (known(saved) || saved === cloudUnit) ? saved : cloudUnit;
  return shownUnit;
}

export function cloudUnits() {
  return cloudUnit;
}

export function displayUnit() {
  return shownUnit;
}

export function setDisplayUnit(u) {
  shownUnit = u;
  try {
    localStorage.setItem(storageKey, u);
  } catch (e) {
    // storage disabled: the choice lasts for this page
  }
}

// A length in the cloud's units, in the unit shown: "212.7 mm".
export function formatLength(length) {
  const factor = known(cloudUnit) && known(shownUnit) ? METRES[cloudUnit] / METRES[shownUnit] : 1;
  const v = length * factor;
  const text = Math.abs(v) >= 1000 ? v.toFixed(0) : String(Number(v.toPrecision(4)));  // 212.7, 5, 0.1
  return `${text} ${shownUnit}`;
}
