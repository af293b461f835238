// One Web Worker of the robustness map's pool (web/map-workers.js): its own instance of the
// site's WASM module (the compiled module comes from the page, so it is fetched and compiled
// once), the sweep of the current map (SweepRunner), and one run at a time. Every row is the
// line `biped sweep` writes to results.jsonl.
//
// Messages in:  {type: 'init', module} · {type: 'start', generation, spec} · {type: 'run',
//               generation, index}
// Messages out: {type: 'ready'} · {type: 'row', generation, index, row, ms} ·
//               {type: 'error', generation, index, message, fatal}

let glue = null;
let runner = null;
let generation = -1;

function text(e) {
  if (e === undefined || e === null) return 'unknown error';
  if (typeof e === 'string') return e;
  return e.message || String(e);
}

self.onmessage = async (ev) => {
  const m = ev.data;
  try {
    if (m.type === 'init') {
      glue = await import(new URL('../pkg/biped.js', import.meta.url).href);
      await glue.default({ module_or_path: m.module });
      self.postMessage({ type: 'ready' });
    } else if (m.type === 'start') {
      runner?.free();
      runner = null;
      generation = m.generation;
      runner = new glue.SweepRunner(m.spec);
    } else if (m.type === 'run') {
      if (m.generation !== generation || !runner) return; // a cancelled map
      const t0 = performance.now();
      const row = runner.run(m.index);
      self.postMessage({ type: 'row', generation: m.generation, index: m.index, row, ms: performance.now() - t0 });
    }
  } catch (e) {
    // A panic leaves the instance unusable: the pool retires this worker.
    self.postMessage({ type: 'error', generation: m.generation ?? generation, index: m.index ?? -1, message: text(e), fatal: true });
  }
};
