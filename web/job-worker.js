// One Web Worker of the tuner's job pool (web/job-workers.js): its own instance of the core-only
// WebAssembly module (pkg/biped_worker.js: the simulation core and its jobs, no UI; the compiled
// module comes from the pool, so it is fetched and compiled once), and one run at a time of the
// current job of each kind: the robustness map's sweep (each row is the line `biped sweep` writes
// to results.jsonl), the push test's searches, the return map's fixed point.
//
// Messages in:  {type: 'init', module} · {type: 'start', kind, generation, spec} ·
//               {type: 'run', kind, generation, index}
// Messages out: {type: 'ready', ms} · {type: 'row', kind, generation, index, row, ms} ·
//               {type: 'error', kind, generation, index, message, fatal}
// A job that refuses its spec or a run (a preset that falls before the step pushed) is a
// non-fatal error: the job is dropped, the worker stays. Anything else (a panic) leaves the
// instance unusable and is fatal: the pool retires the worker.

let glue = null;
const runners = {}; // kind → { generation, runner, error }

function text(e) {
  if (e === undefined || e === null) return 'unknown error';
  if (typeof e === 'string') return e;
  return e.message || String(e);
}

self.onmessage = async (ev) => {
  const m = ev.data;
  try {
    if (m.type === 'init') {
      const t0 = performance.now();
      glue = await import(new URL('../pkg/biped_worker.js', import.meta.url).href);
      await glue.default({ module_or_path: m.module });
      self.postMessage({ type: 'ready', ms: performance.now() - t0 });
    } else if (m.type === 'start') {
      runners[m.kind]?.runner?.free();
      runners[m.kind] = { generation: m.generation, runner: null, error: null };
      try {
        runners[m.kind].runner = new glue.JobRunner(JSON.stringify(m.spec));
      } catch (e) {
        if (typeof e !== 'string') throw e; // a panic, not a refusal
        runners[m.kind].error = e;
      }
    } else if (m.type === 'run') {
      const r = runners[m.kind];
      if (!r || r.generation !== m.generation) return; // a cancelled job
      if (r.error !== null) {
        self.postMessage({ type: 'error', kind: m.kind, generation: m.generation, index: m.index, message: r.error, fatal: false });
        return;
      }
      const t0 = performance.now();
      let row;
      try {
        row = r.runner.run(m.index);
      } catch (e) {
        if (typeof e !== 'string') throw e;
        self.postMessage({ type: 'error', kind: m.kind, generation: m.generation, index: m.index, message: e, fatal: false });
        return;
      }
      self.postMessage({ type: 'row', kind: m.kind, generation: m.generation, index: m.index, row, ms: performance.now() - t0 });
    }
  } catch (e) {
    self.postMessage({ type: 'error', kind: m.kind, generation: m.generation ?? -1, index: m.index ?? -1, message: text(e), fatal: true });
  }
};
