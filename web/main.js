// Starts the tuner in the page's canvas and puts its JS API on `window.biped`.
//
// The wasm-bindgen glue (`--target web`) is in ../pkg/ of the built site (scripts/build-web.sh).
// Failures never leave a blank canvas: a missing or broken module, a browser with neither WebGPU
// nor WebGL2 (start() rejects) and a panic inside the app each show a readable message in the
// page, with the details in the console.

import { JobPool } from './job-workers.js';
import { Recorder } from './recorder.js';

const GLUE = new URL('../pkg/biped.js', import.meta.url).href;
const PANIC_POLL_MS = 500;

const $ = (id) => document.getElementById(id);

function showError(title, detail, hint) {
  if (typeof window.bipedShowError === 'function') {
    window.bipedShowError(title, detail, hint);
  } else {
    // The inline script of index.html is missing: write something anyway.
    document.body.textContent = `${title} ${detail || ''}`;
  }
}

function hideLoading() {
  const l = $('biped-loading');
  if (l) l.hidden = true;
}

function message(e) {
  if (e === undefined || e === null) return 'unknown error';
  if (typeof e === 'string') return e;
  if (e instanceof Error) return e.message || String(e);
  try {
    return JSON.stringify(e);
  } catch {
    return String(e);
  }
}

let handle = null;
let started = false;
let rendererChoice = null;
let failure = null;
let pool = null;
/** @type {Recorder | null} */
let recorder = null;

function fail(kind, title, detail, hint, err) {
  if (failure) {
    // The first failure is the one shown (a panic also makes start() reject).
    console.error(`biped: ${title}`, detail, err ?? '');
    return;
  }
  failure = { kind, title, detail };
  console.error(`biped: ${title}`, detail, err ?? '');
  hideLoading();
  showError(title, detail, hint);
}

// Calls into the app; before start (or after a panic) there is no app to ask.
function call(fallback, f) {
  if (!handle || !started) return fallback;
  try {
    return f(handle);
  } catch (e) {
    console.error('biped: call into the app failed:', e);
    return fallback;
  }
}

window.biped = {
  /** True once the first frame has been drawn. */
  ready: () => call(false, (h) => h.ready()),
  /** The app's state as a JSON string (time_s, steps, backend, trace_hash, at_until, view_time_s, events, compare, …). */
  state: () => call('{"ready":false}', (h) => h.state()),
  /** Sets a parameter by key; returns "" or why it was refused. */
  set: (k, v) => call('the app has not started', (h) => h.set(String(k), String(v))),
  /** Opens a share link or its fragment. */
  open: (link) => call(undefined, (h) => h.open(String(link))),
  /** Simulation speed, × real time (0.1 … 10). */
  speed: (x) => call(undefined, (h) => h.speed(Number(x))),
  /** Play (true, the default) or pause (false). */
  play: (on = true) => call(undefined, (h) => h.play(Boolean(on))),
  /** Restart with the current parameters. */
  reset: () => call(undefined, (h) => h.reset()),
  /** Runs a command by name (as commands() lists them: step, step_back, home, undo, …); false for an unknown one. */
  command: (name) => call(false, (h) => h.command_named(String(name))),
  /** The commands as a JSON string: [{name, label, keys, description, enabled}]. */
  commands: () => call('[]', (h) => h.commands()),
  /** The share link of what is loaded. */
  link: () => call('', (h) => h.link()),
  /**
   * The recorded trace in trace.csv columns, byte for byte (a Promise of a string). Built in
   * chunks between which the page gets back to its frames: 120 s of trace are ~110 MB.
   */
  csv: () => readCsv(),
  /** Starts "Download CSV" (the file is formatted over the next frames; state().exporting). */
  downloadCsv: () => call(undefined, (h) => h.download_csv()),
  /**
   * Record (true, the default): a WebM video of the window as drawn, from now; resolves to 0 once
   * recording, or rejects with why not. Stop (false): the file is saved (downloaded); resolves to
   * its size in bytes (0 when nothing was recording). The toolbar's Record does the same.
   */
  record: (on = true) => setRecording(Boolean(on)),
  /** Show (true, the default) or hide (false) the live plots. */
  plots: (on = true) => call(undefined, (h) => h.plots(Boolean(on))),
  /**
   * What the last frame drew (parsed): screen, regions (toolbar, status, params, scene, phase,
   * plots, message …), every parameter's slider and value field, and per plot its frame, axis
   * ranges and the tick labels drawn. Points (CSS pixels at zoom 1).
   */
  layout: () => JSON.parse(call('{}', (h) => h.layout())),
  /** Undo the last edit (the browser's Back); false when there is nothing to undo. */
  undo: () => call(false, (h) => h.undo()),
  /** Redo an undone edit (the browser's Forward); false when there is nothing to redo. */
  redo: () => call(false, (h) => h.redo()),
  /** Show (true) or hide (false) the "what am I looking at" overlay. */
  help: (on = true) => call(undefined, (h) => h.help(Boolean(on))),
  /** Show (true) or hide (false) the keyboard shortcut sheet. */
  shortcuts: (on = true) => call(undefined, (h) => h.shortcuts(Boolean(on))),
  /**
   * The theme: 'system' (the browser's prefers-color-scheme), 'light' or 'dark', kept in this
   * browser's storage; returns "" or why not. state().theme says which one is drawn.
   */
  theme: (name) => call('the app has not started', (h) => h.theme(String(name))),
  /** Show (true) or hide (false) the parameters (the drawer on narrow screens). */
  params: (on = true) => call(undefined, (h) => h.params(Boolean(on))),
  /** Shows the run at time t (s); returns how long the seek took, ms. */
  seek: (t) => call(0, (h) => h.seek(Number(t))),
  /** The run's events as a JSON string (list of {time, kind, key, value | impulse, duration, text}). */
  events: () => call('[]', (h) => h.events()),
  /** A push of ix, iy N·s over dur s (default 0.1) at the time viewed; returns "" or why not. */
  push: (ix, iy, dur = 0.1) => call('the app has not started', (h) => h.push(Number(ix), Number(iy), Number(dur))),
  /** Record live edits as timed events (true) or make them the run's own values (false, the default). */
  record_events: (on = true) => call(undefined, (h) => h.record_events(Boolean(on))),
  /** Fork at the time shown (true): the next edit there is an event of a new run B; false: not. */
  fork: (on = true) => call(undefined, (h) => h.fork(Boolean(on))),
  /** "Pin as A": keep this run for comparison; returns "" or why not. */
  pin: () => call('the app has not started', (h) => h.pin()),
  /** Drop run A. */
  unpin: () => call(undefined, (h) => h.unpin()),
  /** The run library as a JSON string: {runs: [{index, name, link, shown, done}], columns, window_s, rows: [{key, label, unit, values}]}. */
  library: () => call('{}', (h) => h.library()),
  /** Keeps the current run in the library (kept across reloads) as NAME; "" or why not. */
  library_add: (name) => call('the app has not started', (h) => h.library_add(String(name))),
  /** Forgets run INDEX of the library; "" or why not. */
  library_remove: (index) => call('the app has not started', (h) => h.library_remove(Number(index))),
  /** Shows (true) or hides run INDEX of the library beside the current one; "" or why not. */
  library_show: (index, on = true) => call('the app has not started', (h) => h.library_show(Number(index), Boolean(on))),
  /** Opens run INDEX of the library as the current run; "" or why not. */
  library_open: (index) => call('the app has not started', (h) => h.library_open(Number(index))),
  /** The A/B table as a JSON string, or "null" when nothing is pinned. */
  compare: () => call('null', (h) => h.compare()),
  /** Starts a robustness map from a JSON sweep definition; returns "" or why not. */
  map: (spec) => call('the app has not started', (h) => h.map(typeof spec === 'string' ? spec : JSON.stringify(spec))),
  /** The map as JSON: done, total, cells (axis values, success, metrics, link, trace_hash). */
  map_state: () => call('{}', (h) => h.map_state()),
  /** Opens cell INDEX of the map in the main view; returns "" or why not. */
  map_open: (index) => call('the app has not started', (h) => h.map_open(Number(index))),
  /** The map's results.jsonl so far (what "Download results" saves). */
  map_results: () => call('', (h) => h.map_results()),
  /** Worker count and per-run times of the current map (benchmarks); the same as job_pool(). */
  map_pool: () => (pool ? pool.stats() : null),
  /** The job pool: workers, the worker module's compile and instantiate times, per-run times by kind. */
  job_pool: () => (pool ? pool.stats() : null),
  /**
   * The renderer for the next load: 'webgpu', 'webgl2' or 'auto' (kept in this browser's
   * storage; ?renderer= in the address wins). Reloads the page with the same link.
   */
  renderer: (name) => setRenderer(String(name)),
  /** The renderer the page chose at start and why ({webgpu, reason}), or null before it chose. */
  renderer_choice: () => rendererChoice,
  /** Starts the push test (biped push-recovery) on the preset shown, in the map's workers;
   * options as JSON or an object ({phases, duration_s, tolerance_mps, settle_steps,
   * walk_after_s, settled_window_s, resolution_ns}, all optional); "" or why not. */
  push_test: (opts = {}) => call('the app has not started', (h) => h.push_test(typeof opts === 'string' ? opts : JSON.stringify(opts))),
  /** The push test as JSON: done, total, running, mass_kg, phases, notices, rect. */
  push_state: () => call('{}', (h) => h.push_state()),
  /** Opens the run of the largest push survived at PHASE (index), forward or backward; "" or why not. */
  push_open: (phase, backward = false) => call('the app has not started', (h) => h.push_open(Number(phase), Boolean(backward))),
  /** Starts an auto-tune (biped tune) from the run shown: SPEC is the search's text
   * ('free=kv,h1;budget=40;seed=1;duration=6;objective=rough') or a share link with a tune=
   * part; "" or why not. */
  tune: (spec) => call('the app has not started', (h) => h.tune(String(spec))),
  /** The auto-tune as JSON: running, generation, evaluations, budget, start_score, best_score,
   * heldout_best_score, best_link, history [{generation, best_score, generation_mean, …}], notices. */
  tune_state: () => call('{}', (h) => h.tune_state()),
  /** Stops the auto-tune (tune_resume goes on). */
  tune_stop: () => call(undefined, (h) => h.tune_stop()),
  /** Resumes a stopped auto-tune. */
  tune_resume: () => call(undefined, (h) => h.tune_resume()),
  /** Makes evaluation INDEX (default: the best) the run's parameters, one undo step; "" or why not. */
  tune_adopt: (index) => call('the app has not started', (h) => h.tune_adopt(index === undefined || index === null ? -1 : Number(index))),
  /** The auto-tune's evaluations so far, as biped tune --out writes evaluations.jsonl. */
  tune_evaluations: () => call('', (h) => h.tune_evaluations()),
  /** The live return map as JSON: pairs [v_n, v_n+1], fixed_point, status, note, rect. */
  return_map_state: () => call('{}', (h) => h.return_map_state()),
  /** Did the app panic? */
  panicked: () => (handle ? safe(() => handle.has_panicked(), false) : false),
  /** Why the page could not start or stopped ({kind, title, detail}), or null. */
  failure: () => failure,
};

// Record: the app holds the wish (its Record command, or record() here); the recorder follows it
// once a frame and reports back what it does, so the toolbar, the status line and state() agree.
function followRecorder() {
  const tick = () => {
    if (failure || !recorder) return;
    const wanted = call(false, (h) => h.record_wanted());
    if (wanted && !recorder.active) {
      const why = recorder.start(call('biped.webm', (h) => h.record_name()));
      if (why) call(undefined, (h) => h.record_report(false, 0, why, -1));
    } else if (!wanted && recorder.active) {
      recorder.stop();
    }
    if (recorder.active) call(undefined, (h) => h.record_report(true, recorder.bytes, '', -1));
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
}

/** @param {boolean} on */
async function setRecording(on) {
  if (!handle || !started || !recorder) throw new Error('the app has not started');
  const rec = recorder;
  if (!on) {
    const done = rec.stopped();
    call(undefined, (h) => h.record(false));
    rec.stop();
    return done;
  }
  if (rec.active) return 0;
  call(undefined, (h) => h.record(true));
  const why = rec.start(call('biped.webm', (h) => h.record_name()));
  if (why) {
    call(undefined, (h) => h.record_report(false, 0, why, -1));
    throw new Error(why);
  }
  return 0;
}

const CSV_ROWS_PER_CHUNK = 1000;

// Reads the frozen trace chunk by chunk, yielding to the page between chunks.
async function readCsv() {
  if (!handle || !started) return '';
  const [id, rows] = call([0, 0], (h) => h.csv_open());
  if (!id) return '';
  const parts = [];
  try {
    for (let start = 0; start === 0 || start < rows; start += CSV_ROWS_PER_CHUNK) {
      const part = call(undefined, (h) => h.csv_chunk(id, start, CSV_ROWS_PER_CHUNK));
      if (part === undefined) throw new Error('the app stopped while the CSV was read');
      parts.push(part);
      await new Promise((r) => setTimeout(r, 0));
    }
  } finally {
    call(undefined, (h) => h.csv_close(id));
  }
  return parts.join('');
}

function safe(f, fallback) {
  try {
    return f();
  } catch {
    return fallback;
  }
}

function watchPanics() {
  const timer = setInterval(() => {
    if (!handle || !safe(() => handle.has_panicked(), false)) return;
    clearInterval(timer);
    started = false;
    const msg = safe(() => handle.panic_message(), null) || 'unknown panic';
    const stack = safe(() => handle.panic_callstack(), null);
    if (stack) console.error('biped: panic call stack:\n' + stack);
    fail(
      'panic',
      'The tuner stopped because of an internal error.',
      msg,
      'Reload the page to start again. If it happens again with the same link, please report it with the link and the console output.',
    );
  }, PANIC_POLL_MS);
}

function watchReady() {
  const tick = () => {
    if (failure) return;
    if (window.biped.ready()) {
      hideLoading();
      document.documentElement.classList.add('biped-ready');
      return;
    }
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
}

// Chromium's device emulation (DevTools' device mode, Playwright's deviceScaleFactor) reports a
// canvas' devicePixelContentBoxSize in CSS pixels while devicePixelRatio says 2. eframe sizes the
// canvas from the former and egui lays out by the latter, so the interface came out twice too big
// and blurred, with no room left for the scene. A real high-DPI screen (or
// --force-device-scale-factor=2) reports the two consistently and is left alone; only the
// inconsistent case gets the backing store it should have. This observer is created after
// eframe's, so it runs after it on every resize.
function fixEmulatedPixelRatio(canvas) {
  if (typeof ResizeObserver !== 'function') return;
  const ro = new ResizeObserver((entries) => {
    const e = entries[entries.length - 1];
    const dpr = window.devicePixelRatio || 1;
    if (dpr === 1 || !e.devicePixelContentBoxSize || !e.contentBoxSize) return;
    const css = e.contentBoxSize[0];
    const dev = e.devicePixelContentBoxSize[0];
    const consistent = Math.abs(dev.inlineSize - css.inlineSize * dpr) <= 1;
    const emulated = Math.abs(dev.inlineSize - css.inlineSize) <= 1;
    if (consistent || !emulated) return;
    const w = Math.round(css.inlineSize * dpr);
    const h = Math.round(css.blockSize * dpr);
    if (canvas.width !== w || canvas.height !== h) {
      canvas.width = w;
      canvas.height = h;
    }
  });
  ro.observe(canvas, { box: 'content-box' });
}

// The WebGL2 context, made before eframe asks for one (a canvas keeps the attributes of the first
// request). eframe asks with the defaults, which give a 4× multisampled colour buffer and a depth
// buffer: the app needs neither (its shapes carry their own anti-aliasing, nothing is 3-D), and in
// software rendering (SwiftShader) every pixel of them costs. Opaque, since the app clears to an
// opaque colour every frame.
function prepareWebGl2(canvas) {
  try {
    canvas.getContext('webgl2', {
      antialias: false,
      depth: false,
      stencil: false,
      alpha: false,
      premultipliedAlpha: true,
      preserveDrawingBuffer: false,
    });
  } catch {
    // No WebGL2: eframe's own attempt reports it.
  }
}

const RENDERER_KEY = 'biped.renderer';

function setRenderer(name) {
  if (!['webgpu', 'webgl2', 'auto'].includes(name)) return `renderer: '${name}' is not webgpu, webgl2 or auto`;
  safe(() => (name === 'auto' ? localStorage.removeItem(RENDERER_KEY) : localStorage.setItem(RENDERER_KEY, name)), null);
  const url = new URL(location.href);
  url.searchParams.delete('renderer');
  location.replace(url.href);
  return '';
}

// The renderer, and why: ?renderer=webgpu|webgl2 in the address, else the choice kept by
// window.biped.renderer(), else WebGPU on a hardware adapter and WebGL2 otherwise. On a fallback
// or software WebGPU adapter (SwiftShader, llvmpipe) the tuner's frame takes ~4× WebGL2's, so
// WebGL2 is the default there.
async function chooseRenderer() {
  const asked = new URLSearchParams(location.search).get('renderer') || safe(() => localStorage.getItem(RENDERER_KEY), null);
  let adapter = null;
  try {
    const gpu = /** @type {any} */ (navigator).gpu;
    adapter = gpu ? await gpu.requestAdapter() : null;
  } catch {
    adapter = null;
  }
  const info = (adapter && adapter.info) || {};
  const name = [info.vendor, info.architecture, info.device, info.description].filter(Boolean).join(' ') || 'unnamed';
  if (asked === 'webgl2') return { webgpu: false, reason: 'WebGL2 as asked (renderer=webgl2)' };
  if (asked === 'webgpu') {
    return adapter
      ? { webgpu: true, reason: `WebGPU as asked (renderer=webgpu), adapter: ${name}` }
      : { webgpu: false, reason: 'WebGPU was asked for but the browser gives no adapter: WebGL2' };
  }
  if (!adapter) return { webgpu: false, reason: 'no WebGPU adapter: WebGL2' };
  const software = adapter.isFallbackAdapter || info.isFallbackAdapter || /swiftshader|llvmpipe|lavapipe|software|basic render/i.test(name);
  if (software) return { webgpu: false, reason: `software WebGPU adapter (${name}): WebGL2 draws this app faster there (renderer=webgpu to override)` };
  return { webgpu: true, reason: `hardware WebGPU adapter (${name})` };
}

async function main() {
  const canvas = /** @type {HTMLCanvasElement} */ ($('biped-canvas'));
  let glue;
  try {
    glue = await import(GLUE);
    await glue.default();
  } catch (e) {
    fail(
      'load',
      'The tuner could not be loaded.',
      `${GLUE}: ${message(e)}`,
      'Reload the page; if it keeps failing, the site build is incomplete (run scripts/build-web.sh) or this browser lacks WebAssembly.',
      e,
    );
    return;
  }
  try {
    handle = new glue.WebHandle();
  } catch (e) {
    fail('load', 'The tuner could not be started.', message(e), '', e);
    return;
  }
  watchPanics();
  try {
    const { webgpu, reason } = await chooseRenderer();
    rendererChoice = { webgpu, reason };
    if (!webgpu) prepareWebGl2(canvas);
    await handle.start(canvas, webgpu, reason);
  } catch (e) {
    if (safe(() => handle.has_panicked(), false)) return; // the panic watcher reports it
    const gpu = 'gpu' in navigator ? 'WebGPU API present but no adapter' : 'no WebGPU';
    const gl = (() => {
      try {
        return document.createElement('canvas').getContext('webgl2') ? 'WebGL2 available' : 'no WebGL2';
      } catch {
        return 'no WebGL2';
      }
    })();
    fail(
      'graphics',
      'This browser cannot draw the tuner: it needs WebGPU or WebGL2.',
      `${message(e)} (${gpu}; ${gl})`,
      'Enable hardware acceleration (or WebGL) in the browser settings, update the browser or graphics driver, or try another browser (current Chrome, Edge, Firefox or Safari).',
      e,
    );
    return;
  }
  if (safe(() => handle.has_panicked(), false)) return; // the panic watcher reports it
  started = true;
  window.bipedStarted = true;
  fixEmulatedPixelRatio(canvas);
  pool = new JobPool(handle);
  recorder = new Recorder(canvas);
  recorder.onfinish = (size, error) => call(undefined, (h) => h.record_report(false, 0, error, size));
  followRecorder();
  watchReady();
}

main().catch((e) => fail('load', 'The tuner could not be started.', message(e), '', e));
