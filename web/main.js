// Starts the tuner in the page's canvas and puts its JS API on `window.biped`.
//
// The wasm-bindgen glue (`--target web`) is in ../pkg/ of the built site (scripts/build-web.sh).
// Failures never leave a blank canvas: a missing or broken module, a browser with neither WebGPU
// nor WebGL2 (start() rejects) and a panic inside the app each show a readable message in the
// page, with the details in the console.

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
let failure = null;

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
  /** The app's state as a JSON string (time_s, steps, backend, trace_hash, at_until, …). */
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
  /** The share link of what is loaded. */
  link: () => call('', (h) => h.link()),
  /** The recorded trace in trace.csv columns. */
  csv: () => call('', (h) => h.csv()),
  /** Show (true, the default) or hide (false) the live plots. */
  plots: (on = true) => call(undefined, (h) => h.plots(Boolean(on))),
  /** Did the app panic? */
  panicked: () => (handle ? safe(() => handle.has_panicked(), false) : false),
  /** Why the page could not start or stopped ({kind, title, detail}), or null. */
  failure: () => failure,
};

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

// WebGPU when the browser gives an adapter, else WebGL2 (the app picks its renderer from this).
async function hasWebGpuAdapter() {
  try {
    return Boolean(navigator.gpu && (await navigator.gpu.requestAdapter()));
  } catch {
    return false;
  }
}

async function main() {
  const canvas = $('biped-canvas');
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
    await handle.start(canvas, await hasWebGpuAdapter());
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
  watchReady();
}

main().catch((e) => fail('load', 'The tuner could not be started.', message(e), '', e));
