// The participant JSON API, and nothing else: one fetch wrapper with retry and backoff.
//
// Every submission carries the step's sequence number, so resending the very same body
// after a dropped connection is safe: the server answers a repeat with the recorded
// result. The body is serialised once and that exact string is resent.

const BACKOFF_MS = [400, 800, 1600, 3200, 6400];
const RETRY_STATUS = new Set([0, 408, 425, 429, 500, 502, 503, 504]);

/** FastAPI's detail: a message, or a list of {loc, msg}; shown to the participant as one line. */
function describe(body) {
  const detail = body && body.detail;
  if (!detail) return "";
  if (typeof detail === "string") return detail;
  if (Array.isArray(detail)) return detail.map((d) => `${(d.loc || []).slice(-1)[0] ?? ""}: ${d.msg}`).join("; ");
  return JSON.stringify(detail);
}

export class ApiError extends Error {
  constructor(status, body) {
    super(describe(body) || `HTTP ${status}`);
    this.status = status;
    this.body = body || {};
  }
}

/**
 * Where the session token lives. A recruitment id (Prolific, MTurk) names one person, so
 * the token goes to localStorage under study + id: a second tab or a reopened link finds
 * it, and a second person on the same machine (another id) does not. Without an id
 * (a shared `label` or none) the token stays in this tab's sessionStorage: a refresh
 * keeps it, a new participant opening the link in a new window starts afresh.
 */
export class TokenStore {
  constructor(slug, params) {
    const person = params.PROLIFIC_PID || params.workerId || "";
    this.key = `trustscout:${slug}:${person ? "id:" + person : "label:" + (params.label || "")}`;
    this.area = person ? window.localStorage : window.sessionStorage;
  }
  get() {
    try { return this.area.getItem(this.key) || window.sessionStorage.getItem(this.key); } catch { return null; }
  }
  set(token) {
    try { this.area.setItem(this.key, token); window.sessionStorage.setItem(this.key, token); } catch { /* private mode */ }
  }
  clear() {
    try { this.area.removeItem(this.key); window.sessionStorage.removeItem(this.key); } catch { /* ignore */ }
  }
}

export class Api {
  /** @param {{base: string, store: TokenStore, onOffline: (on: boolean) => void}} opts */
  constructor({ base, store, onOffline }) {
    this.base = base.replace(/\/$/, "");
    this.store = store;
    this.onOffline = onOffline || (() => {});
    this.wake = null;
    window.addEventListener("online", () => this.wake && this.wake());
  }

  get token() { return this.store.get(); }

  /** Arrive (start or resume) → {token, step, ui, resumed}; the token is kept. A `preview`
   * link parameter (the console's signed test-session token) travels apart from the
   * recruitment parameters. */
  async start(study, params, screen) {
    const { preview, ...recruitment } = params;
    const body = { study, params: recruitment, screen };
    if (preview) body.preview = preview;
    const out = await this.request("POST", "/sessions", body, { auth: false });
    this.store.set(out.token);
    return out;
  }
  /** The current step → {step, ui}. */
  current() { return this.request("GET", "/session"); }
  submit(seq, kind, payload) { return this.request("POST", "/session/steps", { seq, kind, payload }); }
  ask(seq, question, clientTime) {
    return this.request("POST", "/session/questions", { seq, question, client_time: clientTime });
  }
  async withdraw() { return (await this.request("POST", "/session/withdraw", {})).step; }
  /** Test sessions only (403 otherwise): the missions, and a jump to one of them. */
  missions() { return this.request("GET", "/session/missions"); }
  async jump(seq, mission) { return (await this.request("POST", "/session/jump", { seq, mission })).step; }
  events(events, { keepalive = false } = {}) {
    return this.request("POST", "/session/events", { events }, { keepalive, retry: !keepalive });
  }

  /** One request; network failures and 5xx are retried forever with capped backoff. */
  async request(method, path, body, { auth = true, retry = true, keepalive = false } = {}) {
    const data = body === undefined ? undefined : JSON.stringify(body);
    for (let attempt = 0; ; attempt++) {
      let status = 0;
      let parsed = null;
      let retryAfter = 0;
      try {
        const headers = { Accept: "application/json" };
        if (data !== undefined) headers["Content-Type"] = "application/json";
        const token = this.token;
        if (auth && token) headers.Authorization = `Bearer ${token}`;
        const res = await fetch(this.base + path, { method, headers, body: data, keepalive, cache: "no-store" });
        status = res.status;
        retryAfter = Number(res.headers.get("Retry-After")) || 0;
        if (status !== 204) parsed = await res.json().catch(() => null);
      } catch {
        status = 0;  // network down, server gone: retry
      }
      if (status >= 200 && status < 300) {
        if (attempt > 0) this.onOffline(false);
        return parsed;
      }
      if (!retry || !RETRY_STATUS.has(status)) {
        if (attempt > 0) this.onOffline(false);
        throw new ApiError(status, parsed);
      }
      this.onOffline(true);
      const backoff = BACKOFF_MS[Math.min(attempt, BACKOFF_MS.length - 1)] * (0.75 + Math.random() * 0.5);
      await this.pause(Math.min(Math.max(backoff, retryAfter * 1000), 10000));
    }
  }

  pause(ms) {
    return new Promise((resolve) => {
      const timer = setTimeout(done, ms);
      function done() { clearTimeout(timer); resolve(); }
      this.wake = done;
    });
  }
}
