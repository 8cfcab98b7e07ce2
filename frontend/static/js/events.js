// Page events the researcher may want (step shown, tab hidden/visible, window focus):
// batched, sent every few seconds and once more when the page goes away.

const FLUSH_MS = 10000;

export class EventLog {
  constructor(api) {
    this.api = api;
    this.queue = [];
    this.sending = false;
    this.closed = false;
    setInterval(() => this.flush(), FLUSH_MS);
    document.addEventListener("visibilitychange", () => {
      this.add("visibility", { state: document.visibilityState });
      if (document.visibilityState === "hidden") this.flush({ keepalive: true });
    });
    window.addEventListener("focus", () => this.add("focus", {}));
    window.addEventListener("blur", () => this.add("blur", {}));
    window.addEventListener("pagehide", () => this.flush({ keepalive: true }));
  }

  add(type, data) {
    if (this.closed) return;
    this.queue.push({ type, at: performance.now(), data });
  }

  /** After withdrawal the server records nothing more (it answers 409): stop sending. */
  close() {
    this.closed = true;
    this.queue = [];
  }

  /** Sends what is queued; on failure the events go back to the front of the queue. */
  async flush({ keepalive = false } = {}) {
    if (this.closed || !this.queue.length || !this.api.token || (this.sending && !keepalive)) return;
    const batch = this.queue.splice(0, 200);
    this.sending = true;
    try {
      await this.api.events(batch, { keepalive });
    } catch (err) {
      // a refusal (4xx: session over, bad event) is final; only a lost connection re-queues
      if (!(err.status >= 400 && err.status < 500)) this.queue.unshift(...batch);
    } finally {
      this.sending = false;
    }
  }
}
