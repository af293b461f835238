// Auto-tune benchmark of the built site in headless Chromium (not part of the tests): a
// two-parameter tune in the page while the walker walks, sampled every few seconds.
//
//   node tests/web/bench-tune.mjs [--backend webgl2] [--workers 2] [--seconds 180]
//                                 [--spec TEXT] [--preset LINK] [--json FILE]
//
// The default search is the Auto-tune window's default: K_v and the hip height h1 free, the
// `rough` objective, 40 candidates, seed 1, walks of 6 s, from `paper`. Reports, per sample, the
// seconds since Start, the generation, evaluations, the best and start scores, and the main
// view's frame time (the app's own frame_ms and wall ms per frame) and simulated seconds per wall
// second, so "the walker keeps walking" is a number. Needs scripts/build-web.sh.

import fs from 'node:fs';
import { appUrl, launch, sleep, startServer } from './common.mjs';

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.findIndex((a) => a === `--${name}` || a.startsWith(`--${name}=`));
  if (i < 0) return dflt;
  return args[i].includes('=') ? args[i].split('=').slice(1).join('=') : args[i + 1];
};
const backend = opt('backend', 'webgl2');
const workers = Number(opt('workers', '2'));
const seconds = Number(opt('seconds', '180'));
const every = Number(opt('every', '10'));
const preset = opt('preset', 'v=1&preset=paper');
const spec = opt('spec', 'free=kv,h1;budget=40;seed=1;duration=6;objective=rough');
const jsonOut = opt('json', null);

const server = await startServer();
const browser = await launch(backend);
const out = { backend, workers, preset, spec, samples: [] };
try {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1 });
  await context.addInitScript((n) => Object.defineProperty(Navigator.prototype, 'hardwareConcurrency', { get: () => n }), workers);
  const page = await context.newPage();
  await page.goto(appUrl(browser, server.url, preset), { waitUntil: 'load' });
  await page.waitForFunction(() => window.biped.ready() || window.biped.failure(), null, { timeout: 120000 });
  const state = async () => JSON.parse(await page.evaluate(() => window.biped.state()));
  const tune = async () => JSON.parse(await page.evaluate(() => window.biped.tune_state()));
  await sleep(2000);
  // The main view without a search, for comparison.
  {
    const a = await state();
    const w0 = Date.now();
    await sleep(every * 1000);
    const b = await state();
    const wall = (Date.now() - w0) / 1000;
    out.idle = { frame_ms: b.frame_ms, wall_ms_per_frame: (wall * 1000) / Math.max(1, b.frames - a.frames), sim_per_wall: (b.time_s - a.time_s) / wall };
    console.log(JSON.stringify({ idle: out.idle }));
  }
  const refused = await page.evaluate((s) => window.biped.tune(s), spec);
  if (refused) throw new Error(refused);
  const t0 = Date.now();
  let prev = await state();
  let prevWall = Date.now();
  for (;;) {
    await sleep(every * 1000);
    const s = await state();
    const t = await tune();
    const wall = (Date.now() - prevWall) / 1000;
    const sample = {
      t_s: (Date.now() - t0) / 1000,
      generation: t.generation,
      evaluations: t.evaluations,
      start_score: t.start_score,
      best_score: t.best_score,
      heldout_best_score: t.heldout_best_score,
      done: t.done,
      frame_ms: s.frame_ms,
      wall_ms_per_frame: (wall * 1000) / Math.max(1, s.frames - prev.frames),
      sim_per_wall: (s.time_s - prev.time_s) / wall,
      notices: t.notices,
    };
    out.samples.push(sample);
    console.log(JSON.stringify(sample));
    prev = s;
    prevWall = Date.now();
    if (t.done || sample.t_s >= seconds) break;
  }
  const last = out.samples[out.samples.length - 1];
  out.improved = last.best_score !== null && last.start_score !== null && last.best_score > last.start_score;
  out.evaluations_jsonl_lines = (await page.evaluate(() => window.biped.tune_evaluations())).split('\n').filter(Boolean).length;
  console.log(JSON.stringify({ idle: out.idle, improved: out.improved, start_score: last.start_score, best_score: last.best_score, at_s: last.t_s }));
  if (jsonOut) fs.writeFileSync(jsonOut, JSON.stringify(out, null, 2) + '\n');
} finally {
  await browser.close();
  server.stop();
}
