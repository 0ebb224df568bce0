// The colour map's legend over the view: the map's name, a gradient bar and its range with values;
// a diverging map is centred on 0, labelled valley (blue) and ridge (red) for curvature.
import { cssGradient } from './colours.js';

const $ = (id) => document.getElementById(id);

function format(v) {
  if (v === 0) return '0';
  const a = Math.abs(v);
  return a >= 1000 || a < 0.01 ? v.toExponential(2) : v.toPrecision(3).replace(/\.?0+$/, '');
}

// legend: {kind: 'none'|'sequential'|'diverging', name, lo, hi, map(value) -> [r, g, b] in 0..1}
export function showLegend(legend) {
  const box = $('legend');
  if (!legend || legend.kind === 'none') {
    box.hidden = true;
    return;
  }
  box.hidden = false;
  box.dataset.kind = legend.kind;
  const curvature = /curvature/.test(legend.name);
  const name = $('legend-name');
  name.replaceChildren();
  const title = document.createElement('span');
  title.textContent = legend.name;
  name.append(title);
  if (legend.kind === 'diverging') {
    const ends = document.createElement('span');
    ends.textContent = curvature ? 'valley ← → ridge' : '− ← → +';
    name.append(ends);
  }
  $('legend-bar').style.background = cssGradient(legend.map, legend.lo, legend.hi);
  $('legend-lo').textContent = format(legend.lo);
  $('legend-hi').textContent = format(legend.hi);
  $('legend-mid').textContent = legend.kind === 'diverging' ? '0' : format((legend.lo + legend.hi) / 2);
  box.dataset.lo = String(legend.lo);
  box.dataset.hi = String(legend.hi);
}
