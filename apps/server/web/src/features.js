// The feature-line panel (method.md Part B): parameters -> POST /api/features starts a job (the newest
// replaces the one running) -> its progress is polled -> its ridge and valley lines are drawn.
// Servers built without Part B answer 501, and the panel says so and stays disabled.
import { api, ApiError } from './api.js';

const $ = (id) => document.getElementById(id);

// The slider is log2 of a factor on the automatic threshold, so it needs no units.
const sigmaFactor = () => 2 ** Number($('sigma').value);
let usedSigma = null;  // the threshold of the lines shown, 1/unit
function showSigma() {
  const used = usedSigma === null ? '' : ` = ${usedSigma.toPrecision(3)}/unit`;
  $('sigma-value').textContent = `auto ×${sigmaFactor().toFixed(2)}${used}`;
}

export async function initFeatures({ viewer, status, reportError, onLines = () => {} }) {
  const fieldset = $('features-controls');
  try {
    const info = await api('GET', '/api/features');
    const d = info.defaults || {};
    if (d.sigma_factor !== undefined) $('sigma').value = Math.log2(d.sigma_factor);
    if (d.neighbours !== undefined) $('neighbours').value = d.neighbours;
    if (d.slice_spacings !== undefined) $('slice').value = d.slice_spacings;
    showSigma();
  } catch (e) {
    fieldset.disabled = true;
    const notice = $('features-unavailable');
    notice.hidden = false;
    notice.textContent = e instanceof ApiError && e.status === 501
      ? `Not available: ${e.message}.` : `Feature lines unavailable: ${e.message}`;
    return { available: false };
  }

  let current = 0;  // the job whose answers are shown; older jobs' answers are dropped
  let timer = 0;

  const paramsOf = () => {
    // local growth, or the paper's slabs along the ticked world axes
    const axes = $('axis-local').checked ? 'local' : ['x', 'y', 'z'].filter((a) => $(`axis-${a}`).checked);
    return {
      sigma_factor: sigmaFactor(),
      neighbours: Math.round(Number($('neighbours').value)),
      slice_spacings: Number($('slice').value),
      axes,
    };
  };

  async function run() {
    const params = paramsOf();
    if (params.axes.length === 0) {
      $('features-status').textContent = 'choose at least one axis';
      return;
    }
    let job;
    try {
      job = (await api('POST', '/api/features', params)).job;
    } catch (e) {
      reportError(e, 'feature lines');
      return;
    }
    current = job;
    $('features-progress').value = 0;
    for (;;) {
      let s;
      try {
        s = await api('GET', `/api/features/jobs/${job}`);
      } catch (e) {
        if (job === current) reportError(e, 'feature lines');
        return;
      }
      if (job !== current) return;  // a newer job took over
      $('features-progress').value = s.progress;
      $('features-status').textContent = `${s.stage} ${Math.round(s.progress * 100)}% · ${s.seconds.toFixed(1)} s`;
      if (s.state === 'done') {
        const ridges = s.lines.filter((l) => l.kind === 'ridge').length;
        $('features-status').textContent =
          `${ridges} ridge and ${s.lines.length - ridges} valley lines in ${s.seconds.toFixed(1)} s`;
        usedSigma = s.sigma;
        showSigma();
        viewer.setFeatureLines($('features-show').checked ? s.lines : null);
        lastLines = s.lines;
        onLines();
        return;
      }
      if (s.state !== 'running') {
        if (s.state === 'failed') status(`feature lines: ${s.error}`, true);
        $('features-status').textContent = s.state;
        return;
      }
      await new Promise((r) => setTimeout(r, 150));
    }
  }

  let lastLines = null;
  const schedule = () => {
    usedSigma = null;
    showSigma();
    if (!$('features-live').checked) return;
    clearTimeout(timer);
    timer = setTimeout(run, 250);
  };
  for (const id of ['sigma', 'neighbours', 'slice', 'axis-x', 'axis-y', 'axis-z']) $(id).addEventListener('input', schedule);
  $('extract').addEventListener('click', run);
  $('features-show').addEventListener('change', () => viewer.setFeatureLines($('features-show').checked ? lastLines : null));
  return { available: true };
}
