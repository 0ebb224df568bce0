// The latest feature job's lines as `cloudcurves features` writes them: the illustration (lithic
// or analysis style, the chosen views, a scale bar) previewed in the panel and downloadable, and
// lines.json and lines.dxf. The server draws them (GET /api/features/illustration.svg, lines.json,
// lines.dxf); this module asks and shows.
import { request } from './api.js';

const $ = (id) => document.getElementById(id);

// The answer's bytes, or an Error with the server's message.
async function fetchFile(url) {
  const res = await request(url);
  if (!res.ok) {
    let message = `HTTP ${res.status}`;
    try {
      message = (await res.json()).error;
    } catch (e) {
      // not JSON
    }
    throw new Error(message);
  }
  return res.blob();
}

function save(blob, name) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

export function initFeatureFiles({ status }) {
  const buttons = ['drawing-preview', 'drawing-svg', 'lines-json', 'lines-dxf'];
  let previewUrl = null;
  let job = null;  // the finished job shown

  const drawingUrl = () => {
    const views = ['front', 'back', 'left', 'right'].filter((v) => $(`view-${v}`).checked);
    return `/api/features/illustration.svg?views=${views.join(',')}&style=${$('drawing-style').value}`;
  };
  const enable = (on) => {
    for (const id of buttons) $(id).disabled = !on;
  };

  async function preview() {
    const img = $('drawing-preview-img');
    $('drawing-status').textContent = 'drawing…';
    try {
      const blob = await fetchFile(drawingUrl());
      if (previewUrl) URL.revokeObjectURL(previewUrl);
      previewUrl = URL.createObjectURL(blob);
      img.src = previewUrl;
      img.hidden = false;
      $('drawing-status').textContent = '';
    } catch (e) {
      $('drawing-status').textContent = e.message;
    }
  }

  async function download(url, name) {
    try {
      save(await fetchFile(url), name);
      status(`saved ${name}`);
    } catch (e) {
      status(`${name}: ${e.message}`, true);
    }
  }

  $('drawing-preview').addEventListener('click', preview);
  // The preview is small in the panel: a click shows it full size in a tab of its own.
  $('drawing-preview-img').addEventListener('click', () => {
    if (previewUrl) window.open(previewUrl, '_blank');
  });
  $('drawing-svg').addEventListener('click', () => download(drawingUrl(), 'illustration.svg'));
  $('lines-json').addEventListener('click', () => download('/api/features/lines.json', 'lines.json'));
  $('lines-dxf').addEventListener('click', () => download('/api/features/lines.dxf', 'lines.dxf'));
  // A shown preview follows its settings.
  for (const id of ['drawing-style', 'view-front', 'view-back', 'view-left', 'view-right'])
    $(id).addEventListener('change', () => {
      if (!$('drawing-preview-img').hidden) preview();
    });
  enable(false);

  return {
    // A job finished (or was restored): its files can be had; a shown preview is redrawn.
    jobDone(s) {
      job = s;
      enable(s.lines.length > 0);
      $('drawing-status').textContent = s.lines.length ? '' : 'no lines to draw';
      if (!$('drawing-preview-img').hidden && s.lines.length) preview();
    },
    reset() {
      job = null;
      enable(false);
      $('drawing-preview-img').hidden = true;
      $('drawing-status').textContent = '';
    },
    get job() {
      return job;
    },
  };
}
