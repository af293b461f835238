// The robustness map's worker pool: one Web Worker per core (navigator.hardwareConcurrency),
// each with its own instance of the same WASM module (no shared memory, so the page needs no
// cross-origin isolation headers). The app (src/app/robustness.rs) says what to compute
// through WebHandle.map_request(); the pool hands out run indices one at a time to idle
// workers and returns every row with WebHandle.map_row(). A new map cancels the old one: its
// queued runs are dropped, and the rows of runs in flight are ignored.
//
// A worker that fails (its script cannot load, the module does not start, a run throws) is
// retired with a notice in the page; its run goes back to the queue and the others finish the
// map. Only when no worker is left does the map stop.

const WORKER = new URL('./map-worker.js', import.meta.url);
const WASM = new URL('../pkg/biped_bg.wasm', import.meta.url);
const POLL_MS = 50;

export class MapPool {
  constructor(handle, size = navigator.hardwareConcurrency || 2) {
    this.handle = handle;
    this.size = Math.max(1, size | 0);
    this.workers = [];
    this.generation = 0;
    this.spec = null;
    this.queue = [];
    this.module = null;
    this.timer = setInterval(() => this.poll(), POLL_MS);
    this.runMs = [];
  }

  /** Compiles the module once and starts the workers (on the first map). */
  async boot() {
    if (this.booting) return this.booting;
    this.booting = (async () => {
      try {
        this.module = await WebAssembly.compileStreaming(fetch(WASM));
      } catch {
        const bytes = await (await fetch(WASM)).arrayBuffer();
        this.module = await WebAssembly.compile(bytes);
      }
      for (let i = 0; i < this.size; i++) this.spawn(i);
      this.report();
    })();
    return this.booting;
  }

  spawn(i) {
    // The index in the URL names the worker in messages (and lets a test fail one of them).
    const w = { id: i, worker: null, ready: false, busy: null, dead: false, generation: -1 };
    try {
      w.worker = new Worker(`${WORKER.href}?w=${i}`, { type: 'module' });
    } catch (e) {
      this.retire(w, `worker ${i} could not start: ${e.message || e}`);
      this.workers.push(w);
      return;
    }
    w.worker.onmessage = (ev) => this.message(w, ev.data);
    w.worker.onerror = (ev) => {
      ev.preventDefault?.();
      this.retire(w, `worker ${i} failed: ${ev.message || 'its script could not be loaded'}`);
    };
    w.worker.postMessage({ type: 'init', module: this.module });
    this.workers.push(w);
  }

  retire(w, why) {
    if (w.dead) return;
    w.dead = true;
    try {
      w.worker?.terminate();
    } catch {
      // already gone
    }
    if (w.busy !== null && w.busy.generation === this.generation) this.queue.unshift(w.busy.index);
    w.busy = null;
    const alive = this.workers.filter((x) => !x.dead).length;
    const rest = alive > 0 ? `the map goes on with ${alive} worker${alive > 1 ? 's' : ''}` : 'no worker is left: the map stopped';
    console.warn(`biped map: ${why}`);
    this.handle.map_failed(this.generation, `${why}; ${rest}`);
    this.report();
    this.dispatch();
  }

  report() {
    this.handle.map_workers(this.workers.filter((x) => !x.dead).length);
  }

  message(w, m) {
    if (m.type === 'ready') {
      w.ready = true;
      this.dispatch();
    } else if (m.type === 'row') {
      w.busy = null;
      if (m.generation === this.generation) {
        this.runMs.push(m.ms);
        this.handle.map_row(m.generation, m.row);
      }
      this.dispatch();
    } else if (m.type === 'error') {
      this.retire(w, `worker ${w.id} failed${m.index >= 0 ? ` on run ${m.index}` : ''}: ${m.message}`);
    }
  }

  /** Follows the app: a new map replaces the old one, a stop drops everything. */
  poll() {
    let req;
    try {
      req = this.handle.map_request();
    } catch {
      return; // the app stopped
    }
    if (!req) return;
    const r = JSON.parse(req);
    this.generation = r.generation;
    this.queue = [];
    this.spec = null;
    if (r.stop) return;
    this.spec = r.spec;
    this.queue = Array.from({ length: r.runs }, (_, i) => i);
    this.runMs = [];
    this.boot().then(() => this.dispatch());
  }

  dispatch() {
    for (const w of this.workers) {
      if (w.dead || !w.ready || w.busy !== null) continue;
      if (this.queue.length === 0) return;
      if (w.generation !== this.generation) {
        w.worker.postMessage({ type: 'start', generation: this.generation, spec: this.spec });
        w.generation = this.generation;
      }
      const index = this.queue.shift();
      w.busy = { generation: this.generation, index };
      w.worker.postMessage({ type: 'run', generation: this.generation, index });
    }
  }

  /** For benchmarks: per-run times in the workers of the current map, ms. */
  stats() {
    return { workers: this.workers.filter((x) => !x.dead).length, run_ms: this.runMs.slice() };
  }
}
