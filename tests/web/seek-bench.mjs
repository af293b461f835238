// Benchmark of the timeline in the browser: memory of 120 s of history (keyframes and plot
// buffers, and the CSV recording beside them) and the time of a seek to a random time (restore
// the nearest keyframe, re-simulate to the sample), inside the WebAssembly app, on each backend.
// Also the app's own work per frame while scrubbing (update_ms), to set the seek against a
// frame's budget.
//
// Run: node tests/web/seek-bench.mjs [SEEKS] (after scripts/build-web.sh). BIPED_BACKENDS limits
// the backends. Prints one JSON line per backend.

import { appUrl, launch, sleep, startServer } from './common.mjs';

const SEEKS = Number(process.argv[2] || 300);
const LINK = 'v=1&preset=paper&until=120&e=30:push=15,0,0.1&e=60:kv=0.9';
const BACKENDS = (process.env.BIPED_BACKENDS || 'webgpu,webgl2').split(',').map((s) => s.trim()).filter(Boolean);

const server = await startServer();
try {
  for (const backend of BACKENDS) {
    const browser = await launch(backend);
    try {
      const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1 });
      const page = await context.newPage();
      await page.goto(appUrl(browser, server.url, LINK), { waitUntil: 'load' });
      await page.waitForFunction(() => window.biped.ready(), null, { timeout: 120_000, polling: 250 });
      await page.evaluate(() => window.biped.speed(10));
      const t0 = Date.now();
      await page.waitForFunction(() => JSON.parse(window.biped.state()).at_until, null, { timeout: 900_000, polling: 500 });
      const walkWall = (Date.now() - t0) / 1000;
      const s = JSON.parse(await page.evaluate(() => window.biped.state()));
      // Seeks from JavaScript: each call restores a keyframe and re-simulates (timed inside).
      const times = await page.evaluate((n) => {
        let x = 0x2545f491;
        const out = [];
        for (let i = 0; i < n; i++) {
          x ^= x << 13; x ^= x >>> 17; x ^= x << 5; x >>>= 0;
          const t = (x / 2 ** 32) * 120;
          out.push(window.biped.seek(t));
        }
        return out;
      }, SEEKS);
      times.sort((a, b) => a - b);
      const pct = (p) => times[Math.min(times.length - 1, Math.floor((times.length - 1) * p))];
      // Frames while scrubbing: one seek per frame for 5 s, the app's own work in each frame
      // (layout, the plots' windows, the scene) besides the seek.
      const frames = await page.evaluate(async () => {
        const ms = [];
        const end = performance.now() + 5000;
        let x = 0x9e3779b9;
        while (performance.now() < end) {
          x ^= x << 13; x ^= x >>> 17; x ^= x << 5; x >>>= 0;
          window.biped.seek((x / 2 ** 32) * 120);
          await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(() => r())));
          ms.push(JSON.parse(window.biped.state()).update_ms_last);
        }
        return ms;
      });
      await sleep(200);
      const mb = (b) => Math.round((b / 2 ** 20) * 100) / 100;
      console.log(JSON.stringify({
        backend,
        link: LINK,
        simulated_s: s.time_s,
        walk_wall_s: walkWall,
        keyframes: s.keyframes,
        history_mb: mb(s.history_bytes),
        recording_mb: mb(s.recording_bytes),
        seeks: times.length,
        seek_ms_mean: times.reduce((a, b) => a + b, 0) / times.length,
        seek_ms_p50: pct(0.5),
        seek_ms_p99: pct(0.99),
        seek_ms_max: times[times.length - 1],
        scrub_frames: frames.length,
        scrub_update_ms_mean: frames.reduce((a, b) => a + b, 0) / Math.max(1, frames.length),
        scrub_update_ms_max: Math.max(...frames),
      }));
      await context.close();
    } finally {
      await browser.close();
    }
  }
} finally {
  server.stop();
}
