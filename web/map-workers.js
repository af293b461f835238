// The robustness map's worker pool: one Web Worker per core (navigator.hardwareConcurrency),
// each with its own instance of the same WASM module (no shared memory, so the page needs no
// cross-origin isolation headers). The app (src/app/robustness.rs) says what to compute
// through WebHandle.map_request(); the pool hands out run indices one at a time to idle
// workers and returns every row with WebHandle.map_row(). A new map cancels the old one: its
// queued runs are dropped, and the rows of runs in flight are ignored.
//
// The same workers run the tuner's analysis jobs (src/app/jobs.rs: the push test's searches,
// the return map's fixed point), polled with WebHandle.job_request() and returned with
// job_row()/job_failed(). Each kind has its own job and generation; an idle worker takes the
// fixed point first, then the push test's searches, then the map's runs.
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
    // Analysis jobs by kind: {generation, spec, queue}.
    this.jobs = {};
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
    const w = { id: i, worker: null, ready: false, busy: null, dead: false, started: {} };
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
    if (w.busy !== null) {
      if (w.busy.kind === 'map' && w.busy.generation === this.generation) this.queue.unshift(w.busy.index);
      const j = this.jobs[w.busy.kind];
      if (w.busy.kind !== 'map' && j && j.generation === w.busy.generation) j.queue.unshift(w.busy.index);
    }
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
      if ((m.kind || 'map') === 'map') {
        if (m.generation === this.generation) {
          this.runMs.push(m.ms);
          this.handle.map_row(m.generation, m.row);
        }
      } else if (this.jobs[m.kind]?.generation === m.generation) {
        this.handle.job_row(m.kind, m.generation, m.row);
      }
      this.dispatch();
    } else if (m.type === 'error' && !m.fatal && m.kind && m.kind !== 'map') {
      // An analysis job refused its spec or a run: drop the job, keep the worker.
      w.busy = null;
      const j = this.jobs[m.kind];
      if (j && j.generation === m.generation) {
        j.queue = [];
        this.handle.job_failed(m.kind, m.generation, m.message);
      }
      this.dispatch();
    } else if (m.type === 'error') {
      this.retire(w, `worker ${w.id} failed${m.index >= 0 ? ` on run ${m.index}` : ''}: ${m.message}`);
    }
  }

  /** Follows the app: a new map replaces the old one, a stop drops everything; the same for
   * each kind of analysis job. */
  poll() {
    for (;;) {
      let job;
      try {
        job = this.handle.job_request?.();
      } catch {
        return; // the app stopped
      }
      if (!job) break;
      const r = JSON.parse(job);
      this.jobs[r.kind] = { generation: r.generation, spec: r.stop ? null : r.spec, queue: r.stop ? [] : Array.from({ length: r.runs }, (_, i) => i) };
      if (!r.stop) this.boot().then(() => this.dispatch());
    }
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

  /** The next run for an idle worker: the fixed point, the push test, then the map. */
  next() {
    for (const kind of ['fixed', 'push']) {
      const j = this.jobs[kind];
      if (j && j.spec !== null && j.queue.length > 0) return { kind, generation: j.generation, spec: j.spec, index: j.queue.shift() };
    }
    if (this.queue.length > 0) return { kind: 'map', generation: this.generation, spec: this.spec, index: this.queue.shift() };
    return null;
  }

  dispatch() {
    for (const w of this.workers) {
      if (w.dead || !w.ready || w.busy !== null) continue;
      const job = this.next();
      if (job === null) return;
      w.started = w.started || {};
      if (w.started[job.kind] !== job.generation) {
        w.worker.postMessage({ type: 'start', kind: job.kind, generation: job.generation, spec: job.spec });
        w.started[job.kind] = job.generation;
      }
      w.busy = { kind: job.kind, generation: job.generation, index: job.index };
      w.worker.postMessage({ type: 'run', kind: job.kind, generation: job.generation, index: job.index });
    }
  }

  /** For benchmarks: per-run times in the workers of the current map, ms. */
  stats() {
    return { workers: this.workers.filter((x) => !x.dead).length, run_ms: this.runMs.slice() };
  }
}
