// First-load measurement of the built site in headless Chromium (not part of the tests).
//
//   node tests/web/load.mjs [--reps 5] [--backend webgl2] [--mbps N] [--url URL] [--json FILE]
//
// Each repetition launches a fresh Chromium with a fresh context (empty HTTP cache, no compiled
// WebAssembly cached), loads the paper preset and waits for window.biped.ready() (the first frame
// drawn). It records, from the DevTools protocol, the bytes transferred per resource
// (Network.loadingFinished encodedDataLength: the body as sent plus the response headers), the
// Content-Encoding of each response and the Accept-Encoding the browser sent, and, from the page's
// clock, the time from navigation to the first frame. Prints one JSON object: medians over the
// repetitions, per resource and in total, and every run.
//
// The server is `web-build serve --port 0` on dist/ (WEB_BUILD_BIN chooses the binary, e.g. an
// older build to compare with), or --url for one already running. --mbps throttles the download
// (CDP network emulation, 20 ms latency) to show what compression buys on a real link; without it
// the load is over localhost at full speed. Needs scripts/build-web.sh first.

import fs from 'node:fs';
import { appUrl, launch, startServer, WEB_BUILD_BIN } from './common.mjs';

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.findIndex((a) => a === `--${name}` || a.startsWith(`--${name}=`));
  if (i < 0) return dflt;
  return args[i].includes('=') ? args[i].split('=').slice(1).join('=') : args[i + 1];
};
const reps = Number(opt('reps', '5'));
const backend = opt('backend', 'webgl2');
const mbps = opt('mbps', null) === null ? null : Number(opt('mbps', null));
const givenUrl = opt('url', null);
const jsonOut = opt('json', null);
const T_READY_MS = 180000;

const median = (xs) => {
  const s = [...xs].filter((x) => Number.isFinite(x)).sort((a, b) => a - b);
  if (s.length === 0) return null;
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
};
const round = (x, d = 1) => (x === null ? null : Math.round(x * 10 ** d) / 10 ** d);
const headerOf = (headers, name) => {
  for (const [k, v] of Object.entries(headers || {})) {
    if (k.toLowerCase() === name) return v;
  }
  return null;
};

async function once(url) {
  const browser = await launch(backend);
  try {
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1 });
    const page = await context.newPage();
    const cdp = await context.newCDPSession(page);
    const byId = new Map();
    const entry = (id) => {
      if (!byId.has(id)) byId.set(id, {});
      return byId.get(id);
    };
    cdp.on('Network.requestWillBeSent', (e) => Object.assign(entry(e.requestId), { url: e.request.url }));
    cdp.on('Network.requestWillBeSentExtraInfo', (e) => {
      // The headers the network stack really sent (Accept-Encoding is added there).
      entry(e.requestId).accept_encoding = headerOf(e.headers, 'accept-encoding');
    });
    cdp.on('Network.responseReceived', (e) =>
      Object.assign(entry(e.requestId), {
        status: e.response.status,
        content_encoding: headerOf(e.response.headers, 'content-encoding') ?? 'identity',
        content_type: headerOf(e.response.headers, 'content-type'),
        from_cache: Boolean(e.response.fromDiskCache || e.response.fromPrefetchCache),
      }),
    );
    cdp.on('Network.loadingFinished', (e) => {
      entry(e.requestId).bytes = e.encodedDataLength;
    });
    cdp.on('Network.loadingFailed', (e) => {
      entry(e.requestId).failed = e.errorText;
    });
    await cdp.send('Network.enable');
    if (mbps) {
      const bytesPerSecond = (mbps * 1e6) / 8;
      await cdp.send('Network.emulateNetworkConditions', {
        offline: false,
        latency: 20,
        downloadThroughput: bytesPerSecond,
        uploadThroughput: bytesPerSecond,
      });
    }

    await page.goto(appUrl(browser, url, 'v=1&preset=paper'), { waitUntil: 'commit' });
    await page.waitForFunction(
      () => {
        const b = window.biped;
        if (b && (b.ready() || b.failure())) {
          /** @type {any} */ (window).__firstFrameMs ??= performance.now();
          return true;
        }
        return false;
      },
      null,
      { polling: 10, timeout: T_READY_MS },
    );
    const failure = await page.evaluate(() => window.biped.failure());
    if (failure) throw new Error(`the page failed: ${JSON.stringify(failure)}`);
    const timing = await page.evaluate(() => {
      const nav = /** @type {PerformanceNavigationTiming} */ (performance.getEntriesByType('navigation')[0]);
      const wasm = /** @type {PerformanceResourceTiming[]} */ (performance.getEntriesByType('resource')).find((r) => r.name.endsWith('.wasm'));
      return {
        ready_ms: /** @type {any} */ (window).__firstFrameMs,
        dom_content_loaded_ms: nav ? nav.domContentLoadedEventEnd : null,
        wasm_response_end_ms: wasm ? wasm.responseEnd : null,
        wasm_transfer_size: wasm ? wasm.transferSize : null,
      };
    });
    // Late requests (the favicon) finish; the module is long done by the first frame.
    await page.waitForTimeout(500);
    const resources = [...byId.values()]
      .filter((r) => r.url && !r.url.startsWith('data:'))
      .map((r) => ({ path: new URL(r.url).pathname, ...r, url: undefined }));
    const total = resources.reduce((a, r) => a + (r.bytes ?? 0), 0);
    return { total_bytes: total, ...timing, resources, chromium: browser.version() };
  } finally {
    await browser.close();
  }
}

async function main() {
  let server = null;
  let url = givenUrl;
  if (!url) {
    server = await startServer();
    url = server.url;
  }
  const runs = [];
  let chromium = null;
  try {
    for (let i = 0; i < reps; i++) {
      const r = await once(url);
      runs.push(r);
      process.stderr.write(
        `load: run ${i + 1}/${reps}: ${r.total_bytes} bytes, first frame at ${Math.round(r.ready_ms)} ms\n`,
      );
    }
    chromium = runs[0]?.chromium ?? null;
  } finally {
    if (server) server.stop();
  }

  const paths = [...new Set(runs.flatMap((r) => r.resources.map((x) => x.path)))].sort();
  const resources = paths.map((p) => {
    const xs = runs.map((r) => r.resources.find((x) => x.path === p)).filter(Boolean);
    const last = xs[xs.length - 1];
    return {
      path: p,
      status: last.status ?? null,
      content_encoding: last.content_encoding ?? null,
      accept_encoding: last.accept_encoding ?? null,
      bytes: median(xs.map((x) => x.bytes ?? NaN)),
      seen_in_runs: xs.length,
    };
  });
  const wasm = resources.find((r) => r.path.endsWith('.wasm')) ?? null;
  const out = {
    date: new Date().toISOString(),
    url,
    server: givenUrl ? null : WEB_BUILD_BIN,
    chromium,
    backend,
    throttle_mbps: mbps,
    reps,
    median: {
      total_bytes: median(runs.map((r) => r.total_bytes)),
      ready_ms: round(median(runs.map((r) => r.ready_ms))),
      wasm_response_end_ms: round(median(runs.map((r) => r.wasm_response_end_ms))),
      dom_content_loaded_ms: round(median(runs.map((r) => r.dom_content_loaded_ms))),
    },
    wasm: wasm && { path: wasm.path, content_encoding: wasm.content_encoding, bytes: wasm.bytes },
    resources,
    runs: runs.map((r) => ({
      total_bytes: r.total_bytes,
      ready_ms: round(r.ready_ms),
      wasm_response_end_ms: round(r.wasm_response_end_ms),
      wasm_transfer_size: r.wasm_transfer_size,
    })),
  };
  const text = JSON.stringify(out, null, 2);
  if (jsonOut) fs.writeFileSync(jsonOut, text + '\n');
  console.log(text);
}

main().catch((e) => {
  console.error(e);
  process.exit(1);
});
