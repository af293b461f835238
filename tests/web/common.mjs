// Shared by the Node.js smoke test, the browser tests and the benchmark: where things are, the
// native CLI's reference results, the static server and the Chromium launch flags.

import { execFileSync, spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');

/** Cargo's target folder ($CARGO_TARGET_DIR or target/). */
export const TARGET_DIR = process.env.CARGO_TARGET_DIR
  ? path.resolve(ROOT, process.env.CARGO_TARGET_DIR)
  : path.join(ROOT, 'target');

export const DIST = process.env.BIPED_DIST ? path.resolve(process.env.BIPED_DIST) : path.join(ROOT, 'dist');
export const NODE_PKG = process.env.BIPED_NODE_PKG
  ? path.resolve(process.env.BIPED_NODE_PKG)
  : path.join(TARGET_DIR, 'wasm', 'web-node');
export const BIPED_BIN = process.env.BIPED_BIN || path.join(TARGET_DIR, 'release', 'biped');
export const WEB_BUILD_BIN = process.env.WEB_BUILD_BIN || path.join(TARGET_DIR, 'release', 'web-build');
export const ARTIFACTS = path.join(ROOT, 'artifacts');
export const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';

export function need(file, hint) {
  if (!fs.existsSync(file)) {
    throw new Error(`${file} is missing: ${hint}`);
  }
  return file;
}

/** `biped run --preset LINK [extra…]`: the summary (its one JSON line on stdout). */
export function cliRun(link, extra = []) {
  need(BIPED_BIN, 'build it with `cargo build --release --bin biped`');
  const out = execFileSync(BIPED_BIN, ['run', '--preset', link, ...extra], {
    encoding: 'utf8',
    maxBuffer: 64 << 20,
  });
  const line = out
    .split('\n')
    .map((l) => l.trim())
    .filter((l) => l.startsWith('{'))
    .pop();
  if (!line) throw new Error(`biped run --preset '${link}' printed no JSON line:\n${out}`);
  return JSON.parse(line);
}

/** The CLI's trace.csv for LINK over DURATION seconds. */
export function cliCsv(link, duration) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'biped-csv-'));
  try {
    cliRun(link, ['--duration', String(duration), '--out', dir]);
    return fs.readFileSync(path.join(dir, 'trace.csv'), 'utf8');
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
}

/** Where two strings first differ, for readable failures on long CSVs. */
export function firstDifference(a, b) {
  const n = Math.min(a.length, b.length);
  let i = 0;
  while (i < n && a[i] === b[i]) i++;
  if (i === n && a.length === b.length) return null;
  const line = a.slice(0, i).split('\n').length;
  return `first difference at byte ${i} (line ${line}; lengths ${a.length} vs ${b.length}):\n` +
    `  got:  ${JSON.stringify(a.slice(Math.max(0, i - 40), i + 60))}\n` +
    `  want: ${JSON.stringify(b.slice(Math.max(0, i - 40), i + 60))}`;
}

/** Starts `web-build serve` on a free port; resolves to {url, stop()}. */
export function startServer(dir = DIST) {
  need(WEB_BUILD_BIN, 'run scripts/build-web.sh');
  need(path.join(dir, 'index.html'), 'run scripts/build-web.sh');
  return new Promise((resolve, reject) => {
    const p = spawn(WEB_BUILD_BIN, ['serve', '--dir', dir, '--port', '0'], {
      stdio: ['ignore', 'pipe', 'pipe'],
    });
    let out = '';
    let err = '';
    const timer = setTimeout(() => {
      p.kill();
      reject(new Error(`the server did not start in 20 s:\n${out}${err}`));
    }, 20000);
    p.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:(\d+)\//);
      if (m) {
        clearTimeout(timer);
        resolve({
          url: m[0],
          stop: () => p.kill(),
          stderr: () => err,
        });
      }
    });
    p.stderr.on('data', (d) => {
      err += d;
    });
    p.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`the server exited (${code}):\n${out}${err}`));
    });
  });
}

/** Flags every launch gets (Playwright adds --headless and a fresh --user-data-dir). */
export const BASE_FLAGS = [
  '--no-sandbox',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--disable-quic',
];

/**
 * Per backend: the flags that give Chromium a SwiftShader adapter for it.
 *
 * WebGPU also needs ANGLE on Vulkan (`--use-angle=vulkan`): with Playwright's default
 * `--use-angle=swiftshader-webgl` the app runs on WebGPU but nothing of the page reaches the
 * screenshots (one white colour). WebGL2 must not get `--use-angle=vulkan`.
 */
export const BACKEND_FLAGS = {
  webgpu: ['--enable-unsafe-webgpu', '--enable-features=Vulkan', '--use-vulkan=swiftshader', '--use-angle=vulkan'],
  webgl2: ['--enable-unsafe-swiftshader', '--use-angle=swiftshader'],
  none: ['--disable-webgl', '--disable-3d-apis', '--disable-gpu'],
};

/** Launches the system Chromium headless for BACKEND ('webgpu', 'webgl2' or 'none'). */
export async function launch(backend, extraArgs = []) {
  const { chromium } = await import('playwright-core');
  need(CHROMIUM, 'install Chromium (scripts/setup.sh)');
  const browser = await chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: [...BASE_FLAGS, ...BACKEND_FLAGS[backend], ...extraArgs],
    // Playwright appends this after our flags (so it would win); the backend flags choose ANGLE.
    ignoreDefaultArgs: ['--use-angle=swiftshader-webgl'],
    timeout: 60000,
  });
  BACKENDS.set(browser, backend);
  return browser;
}

/** The backend each browser was launched for. */
const BACKENDS = new WeakMap();

/**
 * The app's address for BROWSER with fragment HASH: pages ask the app for the backend the
 * browser was launched for (on SwiftShader's WebGPU adapter the app would pick WebGL2 by itself,
 * software WebGPU drawing it slower).
 */
export function appUrl(browser, serverUrl, hash = '') {
  const backend = BACKENDS.get(browser);
  const query = backend === 'webgpu' || backend === 'webgl2' ? `?renderer=${backend}` : '';
  return serverUrl + query + (hash ? `#${hash}` : '');
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// --- Screenshots ---------------------------------------------------------------------------

/** Decodes an 8-bit, non-interlaced PNG (what Chromium writes) to RGBA. */
export async function decodePng(buf) {
  const zlib = await import('node:zlib');
  const sig = '89504e470d0a1a0a';
  if (buf.subarray(0, 8).toString('hex') !== sig) throw new Error('not a PNG');
  let off = 8;
  let width = 0;
  let height = 0;
  let depth = 0;
  let ctype = 0;
  let interlace = 0;
  let palette = null;
  const idat = [];
  while (off < buf.length) {
    const len = buf.readUInt32BE(off);
    const type = buf.toString('latin1', off + 4, off + 8);
    const data = buf.subarray(off + 8, off + 8 + len);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      depth = data[8];
      ctype = data[9];
      interlace = data[12];
    } else if (type === 'PLTE') {
      palette = data;
    } else if (type === 'IDAT') {
      idat.push(data);
    } else if (type === 'IEND') {
      break;
    }
    off += 12 + len;
  }
  if (depth !== 8 || interlace !== 0) throw new Error(`unsupported PNG (depth ${depth}, interlace ${interlace})`);
  const channels = { 0: 1, 2: 3, 3: 1, 4: 2, 6: 4 }[ctype];
  if (!channels) throw new Error(`unsupported PNG colour type ${ctype}`);
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  const pix = Buffer.alloc(stride * height);
  let prev = Buffer.alloc(stride);
  for (let y = 0; y < height; y++) {
    const f = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    const cur = pix.subarray(y * stride, (y + 1) * stride);
    for (let i = 0; i < stride; i++) {
      const a = i >= channels ? cur[i - channels] : 0;
      const b = prev[i];
      const c = i >= channels ? prev[i - channels] : 0;
      let v = line[i];
      if (f === 1) v += a;
      else if (f === 2) v += b;
      else if (f === 3) v += (a + b) >> 1;
      else if (f === 4) {
        const p = a + b - c;
        const pa = Math.abs(p - a);
        const pb = Math.abs(p - b);
        const pc = Math.abs(p - c);
        v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      cur[i] = v & 255;
    }
    prev = cur;
  }
  const rgba = new Uint8Array(width * height * 4);
  for (let i = 0; i < width * height; i++) {
    const s = i * channels;
    let r;
    let g;
    let b;
    let al = 255;
    if (ctype === 3) {
      [r, g, b] = [palette[pix[s] * 3], palette[pix[s] * 3 + 1], palette[pix[s] * 3 + 2]];
    } else if (channels <= 2) {
      r = g = b = pix[s];
      if (channels === 2) al = pix[s + 1];
    } else {
      [r, g, b] = [pix[s], pix[s + 1], pix[s + 2]];
      if (channels === 4) al = pix[s + 3];
    }
    rgba.set([r, g, b, al], i * 4);
  }
  return { width, height, data: rgba };
}

function clampRect(img, rect) {
  const r = rect ?? { x: 0, y: 0, width: img.width, height: img.height };
  const x0 = Math.max(0, Math.floor(r.x));
  const y0 = Math.max(0, Math.floor(r.y));
  const x1 = Math.min(img.width, Math.floor(r.x + r.width));
  const y1 = Math.min(img.height, Math.floor(r.y + r.height));
  return { x0, y0, x1, y1 };
}

/** Distinct colours and the share of the most common one, in RECT (default: all). */
export function colourStats(img, rect) {
  const { x0, y0, x1, y1 } = clampRect(img, rect);
  const counts = new Map();
  for (let y = y0; y < y1; y++) {
    for (let x = x0; x < x1; x++) {
      const i = (y * img.width + x) * 4;
      const k = (img.data[i] << 16) | (img.data[i + 1] << 8) | img.data[i + 2];
      counts.set(k, (counts.get(k) ?? 0) + 1);
    }
  }
  const total = Math.max(1, (x1 - x0) * (y1 - y0));
  let top = 0;
  for (const c of counts.values()) top = Math.max(top, c);
  return { distinct: counts.size, dominant: top / total, pixels: total };
}

/** Pixels of RECT whose colour differs (by more than 24 in some channel) between A and B. */
export function changedPixels(a, b, rect) {
  const { x0, y0, x1, y1 } = clampRect(a, rect);
  let n = 0;
  for (let y = y0; y < y1; y++) {
    for (let x = x0; x < x1; x++) {
      const i = (y * a.width + x) * 4;
      if (
        Math.abs(a.data[i] - b.data[i]) > 24 ||
        Math.abs(a.data[i + 1] - b.data[i + 1]) > 24 ||
        Math.abs(a.data[i + 2] - b.data[i + 2]) > 24
      ) {
        n++;
      }
    }
  }
  return n;
}

// --- Pages of the app -----------------------------------------------------------------------

/**
 * A fresh context and page at SERVER_URL (with HASH) of the given VIEWPORT and device scale,
 * recording every error it reports (console errors, uncaught exceptions, failed requests, HTTP
 * errors). ROUTE(context), if given, installs request routes before the page opens.
 * @param {import('playwright-core').Browser} browser
 * @param {string} serverUrl
 * @param {string} [hash]
 * COLOR_SCHEME is the page's `prefers-color-scheme` (Playwright's default: light).
 * @param {{viewport?: {width: number, height: number}, scale?: number, colorScheme?: 'light' | 'dark', route?: (c: import('playwright-core').BrowserContext) => Promise<unknown>}} [options]
 */
export async function openApp(browser, serverUrl, hash = '', { viewport = { width: 1280, height: 800 }, scale = 1, colorScheme = 'light', route = undefined } = {}) {
  const context = await browser.newContext({ viewport, deviceScaleFactor: scale, colorScheme, acceptDownloads: true });
  if (route) await route(context);
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(`console.error: ${m.text()}`);
  });
  page.on('pageerror', (e) => errors.push(`uncaught: ${e.message}`));
  page.on('requestfailed', (r) => errors.push(`request failed: ${r.url()} (${r.failure()?.errorText})`));
  page.on('response', (r) => {
    if (r.status() >= 400) errors.push(`HTTP ${r.status()}: ${r.url()}`);
  });
  await page.goto(appUrl(browser, serverUrl, hash), { waitUntil: 'load' });
  return { page, context, errors };
}

/**
 * Asserts that the app in PAGE draws with the backend its browser was launched for (see
 * assertBackend); a browser launched for no backend ('none') is not checked.
 * @param {import('playwright-core').Page} page
 */
export async function assertLaunchedBackend(page) {
  const backend = BACKENDS.get(page.context().browser());
  if (backend === 'webgpu' || backend === 'webgl2') await assertBackend(page, backend);
}

/**
 * Asserts that the app draws with BACKEND (the page could otherwise fall back to WebGL2 without
 * a WebGPU adapter, and a "webgpu" test would silently test WebGL2). Call once the app is ready.
 */
export async function assertBackend(page, backend) {
  const s = await appState(page);
  if (s.backend !== backend) {
    throw new Error(`the app draws with '${s.backend}' (${s.backend_reason}), not '${backend}'`);
  }
}

/**
 * The app's state (window.biped.state(), parsed).
 * @returns {Promise<import('../../web/biped').State>}
 */
export const appState = async (page) => JSON.parse(await page.evaluate(() => window.biped.state()));

/**
 * What the app's last frame drew (window.biped.layout()).
 * @returns {Promise<import('../../web/biped').LayoutInfo>}
 */
export const appLayout = (page) => page.evaluate(() => window.biped.layout());

/** Waits until FN (run in the page) is true; on timeout says what the app's state was. */
export async function waitFor(page, fn, arg, what, timeout = 150_000) {
  try {
    await page.waitForFunction(fn, arg, { timeout, polling: 250 });
  } catch (e) {
    let s = '(no state)';
    try {
      s = await page.evaluate(() => window.biped.state());
    } catch {
      // the page is gone
    }
    throw new Error(`timed out waiting for ${what}: ${e.message.split('\n')[0]}\nstate: ${s}`);
  }
}
