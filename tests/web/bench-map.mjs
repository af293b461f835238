// Robustness-map benchmark of the built site in headless Chromium (not part of the tests).
//
//   node tests/web/bench-map.mjs [--backend webgl2] [--repeat 2] [--seconds 5] [--json FILE]
//                                [--duration 20] [--workers N]
//
// The map: random steps, step height 0–5 cm × desired speed 0.4–1.1 m/s, 8 × 8 cells × 2 seeds,
// 20-s walks (128 runs) — the same sweep as
//   biped sweep --preset rough-steps --axis steph=0:0.05:8 --axis vdes=0.4:1.1:8 --seeds 2 \
//       --duration 20 --out DIR
// Reports per repeat: wall time from map() to the last row; worker start-up (map() to the
// first row, which includes compiling nothing: the module is compiled once per page); the
// runs' own time in the workers (sum and mean, from the pool's per-run timer); and the main
// view's frame time without a map and while the map computes. Needs scripts/build-web.sh.

import fs from 'node:fs';
import { appUrl, launch, sleep, startServer } from './common.mjs';

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.findIndex((a) => a === `--${name}` || a.startsWith(`--${name}=`));
  if (i < 0) return dflt;
  return args[i].includes('=') ? args[i].split('=').slice(1).join('=') : args[i + 1];
};
const backend = opt('backend', 'webgl2');
const repeat = Number(opt('repeat', '2'));
const seconds = Number(opt('seconds', '5'));
const duration = Number(opt('duration', '20'));
const workers = opt('workers', null);
const jsonOut = opt('json', null);

const SPEC = {
  axes: [
    { key: 'steph', lo: 0, hi: 0.05, n: 8 },
    { key: 'vdes', lo: 0.4, hi: 1.1, n: 8 },
  ],
  seeds: 2,
  duration,
};

const state = async (page) => JSON.parse(await page.evaluate(() => window.biped.state()));

async function frames(page, secs) {
  const s0 = await state(page);
  const w0 = Date.now();
  await sleep(secs * 1000);
  const s1 = await state(page);
  const wall = (Date.now() - w0) / 1000;
  return {
    wall_ms_per_frame: (wall * 1000) / Math.max(1, s1.frames - s0.frames),
    frame_ms: s1.frame_ms,
    sim_per_wall: (s1.time_s - s0.time_s) / wall,
  };
}

const server = await startServer();
const browser = await launch(backend);
const out = { backend, spec: SPEC, runs: [] };
try {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1 });
  if (workers) {
    await context.addInitScript((n) => Object.defineProperty(Navigator.prototype, 'hardwareConcurrency', { get: () => n }), Number(workers));
  }
  const page = await context.newPage();
  await page.goto(appUrl(browser, server.url, 'v=1&preset=rough-steps'), { waitUntil: 'load' });
  await page.waitForFunction(() => window.biped.ready() || window.biped.failure(), null, { timeout: 120000 });
  out.cores = await page.evaluate(() => navigator.hardwareConcurrency);
  await sleep(2000);
  out.idle = await frames(page, seconds);
  for (let r = 0; r < repeat; r++) {
    // A different duration each repeat would change the sweep; nudge a base key instead so
    // every repeat is a fresh map of the same size.
    const spec = { ...SPEC, preset: `v=1&preset=rough-steps&kv=${0.75 + r * 1e-9}` };
    const t0 = Date.now();
    const refused = await page.evaluate((s) => window.biped.map(JSON.stringify(s)), spec);
    if (refused) throw new Error(refused);
    let first = null;
    let during = null;
    const f0 = await state(page);
    const w0 = Date.now();
    for (;;) {
      await sleep(50);
      const m = JSON.parse(await page.evaluate(() => { const s = JSON.parse(window.biped.map_state()); return JSON.stringify({ done: s.done, total: s.total, running: s.running }); }));
      if (first === null && m.done > 0) first = (Date.now() - t0) / 1000;
      if (m.total > 0 && m.done === m.total) break;
      if (Date.now() - t0 > 600_000) throw new Error('the map took more than 10 minutes');
    }
    const wall = (Date.now() - t0) / 1000;
    const f1 = await state(page);
    during = {
      wall_ms_per_frame: ((Date.now() - w0) * 1) / Math.max(1, f1.frames - f0.frames),
      sim_per_wall: (f1.time_s - f0.time_s) / ((Date.now() - w0) / 1000),
    };
    const pool = await page.evaluate(() => window.biped.map_pool());
    const sum = pool.run_ms.reduce((a, b) => a + b, 0);
    const run = {
      wall_s: wall,
      first_row_s: first,
      workers: pool.workers,
      runs: pool.run_ms.length,
      run_ms_sum: sum,
      run_ms_mean: sum / pool.run_ms.length,
      frames_during_map: during,
    };
    out.runs.push(run);
    console.log(JSON.stringify(run));
  }
  console.log(JSON.stringify({ idle: out.idle, cores: out.cores }));
  if (jsonOut) fs.writeFileSync(jsonOut, JSON.stringify(out, null, 2) + '\n');
} finally {
  await browser.close();
  server.stop();
}
