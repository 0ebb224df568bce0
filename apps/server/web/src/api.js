// The server's JSON API (docs/web.md), and the latest-wins request queue that keeps the page
// responsive while a slider or a drag sends a stream of updates.

// The run's secret, from the address `cloudcurves serve` printed (?token=...): every API call
// carries it, as a header (exports are fetched too, so downloads carry it the same way).
const TOKEN = new URLSearchParams(location.search).get('token');

// The cloud this page shows (GET /api/info's cloud_id): sent with every call, so that once the
// server has opened another cloud it refuses (409) what this page meant for the old one.
let cloudId = null;
export function setCloudId(id) {
  cloudId = id;
}

// The headers every call carries.
export function authHeaders() {
  const headers = {};
  if (TOKEN) headers.Authorization = `Bearer ${TOKEN}`;
  if (cloudId !== null && cloudId !== undefined) headers['X-Cloud-Id'] = String(cloudId);
  return headers;
}

// fetch with the token.
export function request(url, init = {}) {
  const headers = { ...(init.headers || {}), ...authHeaders() };
  return fetch(url, { ...init, headers });
}

// What to tell the designer when the server refuses the page itself.
function refusal(status) {
  if (status === 401) return 'this address lacks the token: open the address cloudcurves serve printed (with ?token=...)';
  if (status === 403) return 'the server refused this page (a wrong token, or an address that is not this server\'s)';
  return null;
}

export class ApiError extends Error {
  constructor(status, message, path) {
    super(message);
    this.status = status;
    this.path = path;
  }
}

// fetch with JSON in and out; a non-2xx answer throws ApiError with the server's message.
export async function api(method, url, body) {
  const init = { method, headers: {} };
  if (body !== undefined) {
    init.headers['Content-Type'] = 'application/json';
    init.body = JSON.stringify(body);
  }
  let res;
  try {
    res = await request(url, init);
  } catch (e) {
    throw new ApiError(0, 'the server does not answer (stopped?)');
  }
  const text = await res.text();
  let json = null;
  try {
    json = text ? JSON.parse(text) : null;
  } catch (e) {
    json = null;
  }
  if (!res.ok) {
    throw new ApiError(res.status, refusal(res.status) || (json && json.error) || `HTTP ${res.status}`, json && json.path);
  }
  return json;
}

export async function binary(url) {
  const res = await request(url);
  if (!res.ok) throw new ApiError(res.status, refusal(res.status) || `HTTP ${res.status} for ${url}`);
  return res.arrayBuffer();
}

// Sends the newest of a stream of requests: at most one in flight; while it runs, newer requests
// replace each other and only the last is sent when it returns. `minInterval` (ms) spaces them.
export class LatestWins {
  constructor(send, { minInterval = 0 } = {}) {
    this.send = send;  // async (request) => result
    this.minInterval = minInterval;
    this.pending = undefined;
    this.running = false;
    this.last = 0;
    this.idleWaiters = [];
  }

  push(request) {
    this.pending = request;
    if (!this.running) this.pump();
  }

  // Resolves when nothing is pending or in flight.
  idle() {
    if (!this.running && this.pending === undefined) return Promise.resolve();
    return new Promise((resolve) => this.idleWaiters.push(resolve));
  }

  async pump() {
    this.running = true;
    try {
      while (this.pending !== undefined) {
        const wait = this.last + this.minInterval - performance.now();
        if (wait > 0) await new Promise((r) => setTimeout(r, wait));
        const request = this.pending;
        this.pending = undefined;
        this.last = performance.now();
        try {
          await this.send(request);
        } catch (e) {
          // send reports its own errors; the queue goes on with newer requests
        }
      }
    } finally {
      this.running = false;
      const waiters = this.idleWaiters;
      this.idleWaiters = [];
      for (const w of waiters) w();
    }
  }
}
