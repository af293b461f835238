// The tuner's job pool: one Web Worker per core (navigator.hardwareConcurrency), each with its
// own instance of the core-only WebAssembly module (pkg/biped_worker_bg.wasm; no shared memory,
// so the page needs no cross-origin isolation headers). The app (src/app/jobs/) says what to
// compute through one protocol for every kind of job:
//   WebHandle.job_request()  → {kind, generation, spec, runs} | {kind, generation, stop: true} | ""
//   WebHandle.job_row(kind, generation, index, row)
//   WebHandle.job_failed(kind, generation, message)
//   WebHandle.job_workers(n)
// Each kind (fixed, push, tune, map) has one job at a time and its own generation: a new job
// replaces the old one, its queued runs are dropped and the rows of runs in flight are ignored.
// An idle worker takes the fixed point first, then the push test's searches, then the
// auto-tune's walks (one generation at a time), then the map's runs.
//
// A worker that fails (its script cannot load, the module does not start, a run panics) is
// retired with a notice in the page; its run goes back to the queue and the others finish the
// jobs. Only when no worker is left do the jobs stop.

const WORKER = new URL('./job-worker.js', import.meta.url);
const WASM = new URL('../pkg/biped_worker_bg.wasm', import.meta.url);
const POLL_MS = 50;
const ORDER = ['fixed', 'push', 'tune', 'map'];

export class JobPool {
  constructor(handle, size = navigator.hardwareConcurrency || 2) {
    this.handle = handle;
    this.size = Math.max(1, size | 0);
    this.workers = [];
    // Jobs by kind: {generation, spec, queue, runMs}.
    this.jobs = {};
    this.module = null;
    this.instantiateMs = [];
    this.timer = setInterval(() => this.poll(), POLL_MS);
  }

  /** Compiles the module once and starts the workers (on the first job). */
  async boot() {
    if (this.booting) return this.booting;
    this.booting = (async () => {
      const t0 = performance.now();
      try {
        this.module = await WebAssembly.compileStreaming(fetch(WASM));
      } catch {
        const bytes = await (await fetch(WASM)).arrayBuffer();
        this.module = await WebAssembly.compile(bytes);
      }
      this.compileMs = performance.now() - t0;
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
      this.workers.push(w);
      this.retire(w, `worker ${i} could not start: ${e.message || e}`);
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
      const j = this.jobs[w.busy.kind];
      if (j && j.generation === w.busy.generation) j.queue.unshift(w.busy.index);
    }
    w.busy = null;
    const alive = this.workers.filter((x) => !x.dead).length;
    const rest = alive > 0 ? `the jobs go on with ${alive} worker${alive > 1 ? 's' : ''}` : 'no worker is left: the jobs stopped';
    console.warn(`biped jobs: ${why}`);
    // A lost worker is news for every running job; the map shows it in its window.
    for (const kind of ORDER) {
      const j = this.jobs[kind];
      if (j && j.spec !== null) this.handle.job_failed(kind, j.generation, `${why}; ${rest}`);
    }
    if (!Object.values(this.jobs).some((j) => j.spec !== null)) this.handle.job_failed('map', 0, `${why}; ${rest}`);
    this.report();
    this.dispatch();
  }

  report() {
    this.handle.job_workers(this.workers.filter((x) => !x.dead).length);
  }

  message(w, m) {
    if (m.type === 'ready') {
      w.ready = true;
      this.instantiateMs.push(m.ms);
      this.dispatch();
    } else if (m.type === 'row') {
      w.busy = null;
      const j = this.jobs[m.kind];
      if (j && j.generation === m.generation) {
        j.runMs.push(m.ms);
        this.handle.job_row(m.kind, m.generation, m.index, m.row);
      }
      this.dispatch();
    } else if (m.type === 'error' && !m.fatal) {
      // A job refused its spec or a run: drop the job, keep the worker.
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

  /** Follows the app: a new job of a kind replaces the old one, a stop drops its work. */
  poll() {
    for (;;) {
      let req;
      try {
        req = this.handle.job_request();
      } catch {
        return; // the app stopped
      }
      if (!req) break;
      const r = JSON.parse(req);
      this.jobs[r.kind] = {
        generation: r.generation,
        spec: r.stop ? null : r.spec,
        queue: r.stop ? [] : Array.from({ length: r.runs }, (_, i) => i),
        runMs: [],
      };
      if (!r.stop) this.boot().then(() => this.dispatch());
    }
  }

  /** The next run for an idle worker, by the kinds' order. */
  next() {
    for (const kind of ORDER) {
      const j = this.jobs[kind];
      if (j && j.spec !== null && j.queue.length > 0) return { kind, generation: j.generation, spec: j.spec, index: j.queue.shift() };
    }
    return null;
  }

  dispatch() {
    for (const w of this.workers) {
      if (w.dead || !w.ready || w.busy !== null) continue;
      const job = this.next();
      if (job === null) return;
      if (w.started[job.kind] !== job.generation) {
        w.worker.postMessage({ type: 'start', kind: job.kind, generation: job.generation, spec: job.spec });
        w.started[job.kind] = job.generation;
      }
      w.busy = { kind: job.kind, generation: job.generation, index: job.index };
      w.worker.postMessage({ type: 'run', kind: job.kind, generation: job.generation, index: job.index });
    }
  }

  /** For benchmarks: live workers, the module's compile time and each worker's instantiate time
   * (ms), and per-run times of the current job of each kind (ms; `run_ms` is the map's). */
  stats() {
    const runs = {};
    for (const [kind, j] of Object.entries(this.jobs)) runs[kind] = j.runMs.slice();
    return {
      workers: this.workers.filter((x) => !x.dead).length,
      compile_ms: this.compileMs ?? null,
      instantiate_ms: this.instantiateMs.slice(),
      run_ms: (this.jobs.map?.runMs ?? []).slice(),
      runs_ms: runs,
    };
  }
}
