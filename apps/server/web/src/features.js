// The feature-line panel (method.md Part B): parameters -> POST /api/features starts a job (the newest
// replaces the one running) -> its progress is polled -> its ridge and valley lines are drawn.
// Servers built without Part B answer 501, and the panel says so and stays disabled.
// Number fields send their value when the edit is finished (Enter, leaving the field, or a pause
// in typing), so typing "15" never starts a job with M = 1; the slider sends its latest value.
// On load the panel shows the server's latest finished job: its lines and its parameters.
import { api, ApiError } from './api.js';
import { initFeatureFiles } from './feature_files.js';

const $ = (id) => document.getElementById(id);

const TYPING_PAUSE_MS = 700;  // a number field commits after this long without a keystroke
const SLIDER_DELAY_MS = 150;  // the slider: latest value wins, a job at most this often

// The slider is log2 of a factor on the automatic threshold, so it needs no units.
const sigmaFactor = () => 2 ** Number($('sigma').value);
let usedSigma = null;  // the threshold of the lines shown, 1/unit
function showSigma() {
  const used = usedSigma === null ? '' : ` = ${usedSigma.toPrecision(3)}/unit`;
  $('sigma-value').textContent = `auto ×${sigmaFactor().toFixed(2)}${used}`;
}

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

// A job's parameters (GET /api/features/jobs/N's params) back into the controls.
function showParams(p) {
  if (p.sigma_factor !== undefined) $('sigma').value = Math.log2(p.sigma_factor);
  if (p.neighbours !== undefined) $('neighbours').value = p.neighbours;
  if (p.slice_spacings !== undefined) $('slice').value = p.slice_spacings;
  if (p.axes !== undefined) {
    const local = p.axes === 'local';
    $('axis-local').checked = local;
    for (const a of ['x', 'y', 'z']) $(`axis-${a}`).checked = !local && p.axes.includes(a);
  }
}

export async function initFeatures({ viewer, status, reportError, onLines = () => {} }) {
  const fieldset = $('features-controls');
  const files = initFeatureFiles({ status, reportError });
  let current = 0;  // the job whose answers are shown; older jobs' answers are dropped
  let lastLines = null;
  let sentKey = '';  // the parameters of the last job started or shown, to send each edit once
  let defaults = {};
  let sliderTimer = 0;

  function showJob(s) {
    const ridges = s.lines.filter((l) => l.kind === 'ridge').length;
    $('features-progress').value = 1;
    $('features-status').textContent =
      `${ridges} ridge and ${s.lines.length - ridges} valley lines in ${s.seconds.toFixed(1)} s`;
    usedSigma = s.sigma;
    showSigma();
    lastLines = s.lines;
    viewer.setFeatureLines($('features-show').checked ? s.lines : null);
    files.jobDone(s);
    onLines();
  }

  async function run({ force = false } = {}) {
    for (const id of ['neighbours', 'slice']) {
      const input = $(id);
      if (!input.checkValidity()) {
        $('features-status').textContent = `${input.labels[0].textContent.trim()}: ${input.validationMessage}`;
        return;
      }
    }
    const params = paramsOf();
    if (params.axes.length === 0) {
      $('features-status').textContent = 'choose at least one axis';
      return;
    }
    const key = JSON.stringify(params);
    if (!force && key === sentKey) return;  // this edit was sent already (a pause, then Enter)
    sentKey = key;
    let job;
    try {
      job = (await api('POST', '/api/features', params)).job;
    } catch (e) {
      sentKey = '';
      reportError(e, 'feature lines');
      return;
    }
    current = job;
    let shown = 0;  // the bar only moves forward within a job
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
      shown = Math.max(shown, s.progress);
      $('features-progress').value = shown;
      $('features-status').textContent = `${s.stage} ${Math.round(shown * 100)}% · ${s.seconds.toFixed(1)} s`;
      if (s.state === 'done') {
        showJob(s);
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

  const live = () => {
    usedSigma = null;
    showSigma();
    return $('features-live').checked;
  };
  // Sliders and boxes: the latest value, soon.
  const soon = () => {
    if (!live()) return;
    clearTimeout(sliderTimer);
    sliderTimer = setTimeout(run, SLIDER_DELAY_MS);
  };
  $('sigma').addEventListener('input', soon);
  for (const id of ['axis-local', 'axis-x', 'axis-y', 'axis-z']) $(id).addEventListener('change', soon);
  // Number fields: when the edit is finished.
  for (const id of ['neighbours', 'slice']) {
    let pause = 0;
    $(id).addEventListener('input', () => {
      clearTimeout(pause);
      if (live()) pause = setTimeout(run, TYPING_PAUSE_MS);
    });
    $(id).addEventListener('change', () => {
      clearTimeout(pause);
      if (live()) run();
    });
  }
  $('extract').addEventListener('click', () => run({ force: true }));
  $('features-show').addEventListener('change', () => viewer.setFeatureLines($('features-show').checked ? lastLines : null));

  // The server's state for the cloud shown: defaults, and the latest finished job if any (a
  // reload, or another tab's extraction).
  async function restore() {
    let info;
    try {
      info = await api('GET', '/api/features');
    } catch (e) {
      fieldset.disabled = true;
      const notice = $('features-unavailable');
      notice.hidden = false;
      notice.textContent = e instanceof ApiError && e.status === 501
        ? `Not available: ${e.message}.` : `Feature lines unavailable: ${e.message}`;
      return false;
    }
    defaults = info.defaults || {};
    showParams(defaults);
    sentKey = '';
    if (info.latest) {
      try {
        const s = await api('GET', `/api/features/jobs/${info.latest}`);
        if (s.state === 'done') {
          showParams(s.params);
          sentKey = JSON.stringify(paramsOf());
          current = s.id;
          showJob(s);
        }
      } catch (e) {
        reportError(e, 'feature lines');
      }
    }
    showSigma();
    return true;
  }

  // Another cloud: nothing of the old one's lines stays.
  function reset() {
    current = 0;
    lastLines = null;
    usedSigma = null;
    viewer.setFeatureLines(null);
    $('features-progress').value = 0;
    $('features-status').textContent = '';
    files.reset();
  }

  const available = await restore();
  return { available, restore, reset };
}
