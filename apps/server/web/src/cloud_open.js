// "Open cloud…": another cloud without restarting the server, from a path on the server's
// computer (POST /api/cloud/open) or a file from this one (POST /api/cloud/upload, the raw bytes).
// One progress bar: an upload's bytes (the first half), then the server's reading of the file. The
// server swaps the cloud only once it has read it, so a bad file leaves the one shown in place.
import { api, authHeaders } from './api.js';

const $ = (id) => document.getElementById(id);
const POLL_MS = 150;

// Sends `file` with XMLHttpRequest, whose upload events give the bytes sent (fetch has none).
function upload(file, onProgress) {
  return new Promise((resolve, reject) => {
    const xhr = new XMLHttpRequest();
    xhr.open('POST', `/api/cloud/upload?name=${encodeURIComponent(file.name)}`);
    for (const [k, v] of Object.entries(authHeaders())) if (k !== 'X-Cloud-Id') xhr.setRequestHeader(k, v);
    xhr.setRequestHeader('Content-Type', 'application/octet-stream');
    xhr.upload.onprogress = (e) => {
      if (e.lengthComputable && e.total > 0) onProgress(e.loaded / e.total);
    };
    xhr.onload = () => {
      let json = null;
      try {
        json = JSON.parse(xhr.responseText);
      } catch (e) {
        json = null;
      }
      if (xhr.status >= 200 && xhr.status < 300 && json) resolve(json);
      else reject(new Error((json && json.error) || `HTTP ${xhr.status}`));
    };
    xhr.onerror = () => reject(new Error(`${file.name}: the upload failed (the server stopped, or refused it)`));
    xhr.send(file);
  });
}

// beforeOpen(): resolves false to stay (the designer cancelled); onOpened(): the server now serves
// the new cloud.
export function initCloudOpen({ status, beforeOpen, onOpened }) {
  let busy = false;
  let shown = 0;
  const bar = $('open-progress');
  const say = (text, error = false) => {
    $('open-status').textContent = text;
    $('open-status').classList.toggle('error', error);
  };
  const advance = (f) => {
    shown = Math.max(shown, f);
    bar.value = shown;
  };

  async function follow(job, from) {
    for (;;) {
      const s = await api('GET', `/api/cloud/jobs/${job}`);
      advance(from + (1 - from) * s.progress);
      if (s.state === 'done') return s;
      if (s.state === 'failed') throw new Error(s.error);
      say(`${s.name}: ${s.stage} ${Math.round(shown * 100)}%`);
      await new Promise((r) => setTimeout(r, POLL_MS));
    }
  }

  async function open(what) {
    if (busy) return;
    if (!(await beforeOpen())) return;
    busy = true;
    $('open-controls').disabled = true;
    shown = 0;
    bar.value = 0;
    bar.hidden = false;
    try {
      let job, from = 0;
      if (what.file) {
        say(`${what.file.name}: sending…`);
        job = (await upload(what.file, (f) => advance(0.5 * f))).job;
        from = 0.5;
      } else {
        say(`${what.path}: opening…`);
        job = (await api('POST', '/api/cloud/open', { path: what.path })).job;
      }
      const s = await follow(job, from);
      const warnings = s.warnings && s.warnings.length ? ` (${s.warnings.join('; ')})` : '';
      say(`opened ${s.name}: ${s.points.toLocaleString()} points${warnings}`);
      await onOpened(s);
      status(`opened ${s.name}`);
    } catch (e) {
      say(e.message, true);
      status(`open cloud: ${e.message}`, true, 8000);
    } finally {
      busy = false;
      $('open-controls').disabled = false;
      bar.hidden = true;
    }
  }

  $('open-path-button').addEventListener('click', () => {
    const path = $('open-path').value.trim();
    if (path) open({ path });
  });
  $('open-path').addEventListener('keydown', (e) => {
    if (e.key === 'Enter') $('open-path-button').click();
  });
  $('open-file').addEventListener('change', () => {
    const file = $('open-file').files[0];
    $('open-file').value = '';
    if (file) open({ file });
  });
  return { get busy() { return busy; } };
}

// Asks what to do with curves the designer has not saved: resolves 'save', 'discard' or 'cancel'.
export function askDiscard(count, cloudName) {
  const dialog = $('discard-dialog');
  $('discard-text').textContent =
    `Opening another cloud discards the ${count} curve${count === 1 ? '' : 's'} drawn on ${cloudName}, ` +
    `which ${count === 1 ? 'has' : 'have'} changed since the last Save design.`;
  return new Promise((resolve) => {
    const done = (answer) => {
      dialog.close();
      resolve(answer);
    };
    $('discard-save').onclick = () => done('save');
    $('discard-go').onclick = () => done('discard');
    $('discard-cancel').onclick = () => done('cancel');
    dialog.oncancel = () => resolve('cancel');
    dialog.showModal();
  });
}
