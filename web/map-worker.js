// One Web Worker of the robustness map's pool (web/map-workers.js): its own instance of the
// site's WASM module (the compiled module comes from the page, so it is fetched and compiled
// once), and one run at a time of the current job of each kind: the map's sweep (SweepRunner;
// every row is the line `biped sweep` writes to results.jsonl) or an analysis job of the tuner
// (AnalysisRunner: the push test's searches, the return map's fixed point).
//
// Messages in:  {type: 'init', module} · {type: 'start', kind, generation, spec} ·
//               {type: 'run', kind, generation, index}
// Messages out: {type: 'ready'} · {type: 'row', kind, generation, index, row, ms} ·
//               {type: 'error', kind, generation, index, message, fatal}
// An analysis job that refuses its spec or a run (a preset that falls before the step pushed)
// is a non-fatal error: the job is dropped, the worker stays. Anything else (a panic) leaves the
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
  const kind = m.kind || 'map';
  try {
    if (m.type === 'init') {
      glue = await import(new URL('../pkg/biped.js', import.meta.url).href);
      await glue.default({ module_or_path: m.module });
      self.postMessage({ type: 'ready' });
    } else if (m.type === 'start') {
      runners[kind]?.runner?.free();
      runners[kind] = { generation: m.generation, runner: null, error: null };
      if (kind === 'map') {
        runners[kind].runner = new glue.SweepRunner(m.spec);
      } else {
        try {
          runners[kind].runner = new glue.AnalysisRunner(kind, m.spec);
        } catch (e) {
          if (typeof e !== 'string') throw e; // a panic, not a refusal
          runners[kind].error = e;
        }
      }
    } else if (m.type === 'run') {
      const r = runners[kind];
      if (!r || r.generation !== m.generation) return; // a cancelled job
      if (r.error !== null) {
        self.postMessage({ type: 'error', kind, generation: m.generation, index: m.index, message: r.error, fatal: false });
        return;
      }
      const t0 = performance.now();
      let row;
      try {
        row = r.runner.run(m.index);
      } catch (e) {
        if (kind === 'map' || typeof e !== 'string') throw e;
        self.postMessage({ type: 'error', kind, generation: m.generation, index: m.index, message: e, fatal: false });
        return;
      }
      self.postMessage({ type: 'row', kind, generation: m.generation, index: m.index, row, ms: performance.now() - t0 });
    }
  } catch (e) {
    self.postMessage({ type: 'error', kind, generation: m.generation ?? -1, index: m.index ?? -1, message: text(e), fatal: true });
  }
};
