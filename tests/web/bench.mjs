// Frame-time benchmark of the built site in headless Chromium (not part of the tests).
//
//   node tests/web/bench.mjs [--backends webgpu,webgl2] [--repeat 3] [--seconds 5]
//                            [--speeds 1,2,3,5,7,10 | --speeds none] [--size 1280x800]
//                            [--json FILE]
//
// Per backend, in the same browser and the same run:
// - the reference page: a trivial page that only clears a 1280×800 canvas on every animation
//   frame (WebGL2 `clear`, or a WebGPU render pass that clears), the floor any page that draws
//   each frame pays on this machine's Chromium (SwiftShader unless the flags give it a GPU);
// - the tuner at 1× with all the live plots shown (and once with them hidden);
// measured alternately `--repeat` times, each for `--seconds`, as wall time per frame (Δ
// performance.now() / Δ frames in the page). The figure that counts is the ratio tuner /
// reference of each round: absolute times on a shared machine move with its load, the ratio of
// two pages measured back to back much less. The spread over the rounds is printed with it.
// Next to wall time, the CPU time Chromium's GPU process (where SwiftShader rasterises) and the
// page's renderer process spent per frame, read from /proc (Linux; omitted elsewhere): the
// attribution of a frame's cost, and steadier than wall time on a loaded machine.
// Then (unless `--speeds none`) the highest simulation speed x at which the app keeps up:
// achieved_speed ≥ 0.95·x and frame_ms ≤ 16.7.
//
// Needs scripts/build-web.sh first (BIPED_DIST=DIR benchmarks another build of the site).

import fs from 'node:fs';
import { appUrl, launch, sleep, startServer } from './common.mjs';

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.findIndex((a) => a === `--${name}` || a.startsWith(`--${name}=`));
  if (i < 0) return dflt;
  return args[i].includes('=') ? args[i].split('=').slice(1).join('=') : args[i + 1];
};
const backends = opt('backends', 'webgpu,webgl2').split(',');
const speedsArg = opt('speeds', '1,2,3,5,7,10');
const speeds = speedsArg === 'none' ? [] : speedsArg.split(',').map(Number);
const seconds = Number(opt('seconds', '5'));
const repeat = Math.max(1, Number(opt('repeat', '3')));
const [width, height] = opt('size', '1280x800').split('x').map(Number);
const jsonOut = opt('json', null);
const FRAME_BUDGET_MS = 16.7;
const REFERENCE_PATH = '__bench_reference.html';

/** The reference page: clears the whole canvas (a new colour each frame) on every animation frame. */
const REFERENCE_HTML = `<!doctype html>
<html><head><meta charset="utf-8"><title>reference: clear the canvas each frame</title>
<style>html,body{margin:0;height:100%;overflow:hidden}canvas{position:absolute;inset:0;width:100%;height:100%;display:block}</style>
</head><body><canvas id="c"></canvas><script type="module">
const backend = new URLSearchParams(location.search).get('backend');
const c = document.getElementById('c');
c.width = Math.round(innerWidth * devicePixelRatio);
c.height = Math.round(innerHeight * devicePixelRatio);
window.ref = { frames: 0, ready: false, error: null, backend };
try {
  let draw;
  if (backend === 'webgpu') {
    const adapter = await navigator.gpu.requestAdapter();
    const device = await adapter.requestDevice();
    const ctx = c.getContext('webgpu');
    ctx.configure({ device, format: navigator.gpu.getPreferredCanvasFormat(), alphaMode: 'opaque' });
    draw = (k) => {
      const enc = device.createCommandEncoder();
      const pass = enc.beginRenderPass({ colorAttachments: [{
        view: ctx.getCurrentTexture().createView(), loadOp: 'clear', storeOp: 'store',
        clearValue: { r: 0.9, g: 0.95, b: 0.5 + 0.5 * (k % 2), a: 1 } }] });
      pass.end();
      device.queue.submit([enc.finish()]);
    };
  } else {
    const gl = c.getContext('webgl2', { antialias: false });
    if (!gl) throw new Error('no WebGL2');
    draw = (k) => {
      gl.clearColor(0.9, 0.95, 0.5 + 0.5 * (k % 2), 1);
      gl.clear(gl.COLOR_BUFFER_BIT);
    };
  }
  const loop = () => {
    draw(window.ref.frames);
    window.ref.frames++;
    requestAnimationFrame(loop);
  };
  requestAnimationFrame(loop);
  window.ref.ready = true;
} catch (e) {
  window.ref.error = String(e);
}
</script></body></html>`;

/** CPU ms used so far by this script's Chromium processes, by process type (Linux /proc). */
function chromiumCpu() {
  const out = {};
  let procs;
  try {
    procs = fs.readdirSync('/proc').filter((d) => /^\d+$/.test(d));
  } catch {
    return null;
  }
  const tick = 10; // ms per clock tick (USER_HZ = 100 on Linux)
  const info = new Map();
  for (const d of procs) {
    try {
      const st = fs.readFileSync(`/proc/${d}/stat`, 'utf8');
      const rest = st.slice(st.lastIndexOf(')') + 2).split(' ');
      const cmd = fs.readFileSync(`/proc/${d}/cmdline`, 'utf8');
      info.set(Number(d), { ppid: Number(rest[1]), ms: (Number(rest[11]) + Number(rest[12])) * tick, cmd });
    } catch {
      // gone meanwhile
    }
  }
  const mine = new Set([process.pid]);
  for (let grew = true; grew; ) {
    grew = false;
    for (const [pid, p] of info) {
      if (!mine.has(pid) && mine.has(p.ppid)) {
        mine.add(pid);
        grew = true;
      }
    }
  }
  for (const pid of mine) {
    const p = info.get(pid);
    if (!p || pid === process.pid) continue;
    const type = (p.cmd.match(/--type=([a-z-]+)/) || [null, 'browser'])[1];
    out[type] = (out[type] || 0) + p.ms;
  }
  return out;
}

const cpuDelta = (a, b, frames) =>
  a && b
    ? { gpu_ms_per_frame: ((b['gpu-process'] || 0) - (a['gpu-process'] || 0)) / Math.max(1, frames),
        renderer_ms_per_frame: ((b.renderer || 0) - (a.renderer || 0)) / Math.max(1, frames) }
    : { gpu_ms_per_frame: NaN, renderer_ms_per_frame: NaN };

const state = async (page) => JSON.parse(await page.evaluate(() => window.biped.state()));
const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : 0.5 * (s[s.length / 2 - 1] + s[s.length / 2]);
};

/** Wall ms per frame over SECS, from a page function returning the frame count; and CPU. */
async function wallPerFrame(page, frames, secs) {
  const read = () => page.evaluate((f) => ({ t: performance.now(), n: new Function(`return ${f}`)() }), frames);
  const a = await read();
  const ca = chromiumCpu();
  await sleep(secs * 1000);
  const b = await read();
  const cb = chromiumCpu();
  return { wall_ms_per_frame: (b.t - a.t) / Math.max(1, b.n - a.n), ...cpuDelta(ca, cb, b.n - a.n) };
}

/** Samples the app's state every 250 ms for SECONDS; returns means and the wall time per frame. */
async function measure(page, secs) {
  const s0 = await state(page);
  const p0 = await page.evaluate(() => performance.now());
  const c0 = chromiumCpu();
  const samples = [];
  const w0 = Date.now();
  while (Date.now() - w0 < secs * 1000) {
    await sleep(250);
    samples.push(await state(page));
  }
  const p1 = await page.evaluate(() => performance.now());
  const c1 = chromiumCpu();
  const s1 = samples[samples.length - 1];
  const wall = (p1 - p0) / 1000;
  const mean = (k) => samples.reduce((a, s) => a + s[k], 0) / samples.length;
  return {
    frame_ms: mean('frame_ms'),
    update_ms: mean('update_ms'),
    wall_ms_per_frame: (wall * 1000) / Math.max(1, s1.frames - s0.frames),
    ...cpuDelta(c0, c1, s1.frames - s0.frames),
    achieved_speed: mean('achieved_speed'),
    sim_per_wall: (s1.time_s - s0.time_s) / wall,
    lagging: samples.some((s) => s.lagging),
    fell: s1.fell,
  };
}

async function reference(context, url, backend) {
  const page = await context.newPage();
  try {
    await page.goto(`${url}${REFERENCE_PATH}?backend=${backend}`, { waitUntil: 'load' });
    await page.waitForFunction(() => /** @type {any} */ (window).ref && (/** @type {any} */ (window).ref.ready || /** @type {any} */ (window).ref.error), null, { timeout: 60000 });
    const err = await page.evaluate(() => /** @type {any} */ (window).ref.error);
    if (err) throw new Error(`reference page on ${backend}: ${err}`);
    await sleep(1500); // warm-up
    return await wallPerFrame(page, 'window.ref.frames', seconds);
  } finally {
    await page.close();
  }
}

async function openApp(context, url, backend) {
  const page = await context.newPage();
  await page.goto(appUrl(context.browser(), url, 'v=1&preset=paper'), { waitUntil: 'load' });
  await page.waitForFunction(() => window.biped.ready() || window.biped.failure(), null, { timeout: 120000 });
  const failure = await page.evaluate(() => window.biped.failure());
  if (failure) throw new Error(`${backend}: ${JSON.stringify(failure)}`);
  return page;
}

async function bench(url, backend) {
  const browser = await launch(backend);
  try {
    const context = await browser.newContext({ viewport: { width, height }, deviceScaleFactor: 1 });
    await context.route(`**/${REFERENCE_PATH}*`, (r) =>
      r.fulfill({ status: 200, contentType: 'text/html', body: REFERENCE_HTML }),
    );
    const rounds = [];
    let got = backend;
    for (let i = 0; i < repeat; i++) {
      const ref = await reference(context, url, backend);
      const page = await openApp(context, url, backend);
      got = (await state(page)).backend;
      await page.evaluate(() => {
        window.biped.plots(true);
        window.biped.speed(1);
      });
      await sleep(3000); // warm-up
      const app = await measure(page, seconds);
      await page.evaluate(() => window.biped.plots(false));
      await sleep(1500);
      const noPlots = await measure(page, seconds);
      await page.close();
      const round = {
        reference_ms: ref.wall_ms_per_frame,
        reference: ref,
        app,
        noPlots,
        ratio: app.wall_ms_per_frame / ref.wall_ms_per_frame,
        gpu_ratio: app.gpu_ms_per_frame / ref.gpu_ms_per_frame,
      };
      rounds.push(round);
      process.stderr.write(
        `  ${backend} round ${i + 1}: reference ${ref.wall_ms_per_frame.toFixed(1)} ms/frame (GPU process ${ref.gpu_ms_per_frame.toFixed(1)}),` +
          ` tuner ${app.wall_ms_per_frame.toFixed(1)} ms/frame (GPU process ${app.gpu_ms_per_frame.toFixed(1)}; plots hidden` +
          ` ${noPlots.wall_ms_per_frame.toFixed(1)}, update ${app.update_ms.toFixed(1)} ms): ratio ${round.ratio.toFixed(2)}\n`,
      );
    }
    const perSpeed = [];
    let maxSpeed = null;
    let maxSpeedKeepingUp = null; // achieved ≥ 0.95·x, whatever the frame time
    if (speeds.length) {
      const page = await openApp(context, url, backend);
      for (const x of speeds) {
        await page.evaluate((v) => {
          window.biped.reset();
          window.biped.speed(v);
        }, x);
        await sleep(2500); // the achieved-speed average settles
        const m = await measure(page, seconds);
        const ok = m.achieved_speed >= 0.95 * x && m.frame_ms <= FRAME_BUDGET_MS && !m.fell;
        perSpeed.push({ speed: x, ...m, ok });
        if (ok) maxSpeed = x;
        if (m.achieved_speed >= 0.95 * x && !m.fell) maxSpeedKeepingUp = x;
        process.stderr.write(
          `  ${backend} ${x}×: achieved ${m.achieved_speed.toFixed(2)}×, frame ${m.frame_ms.toFixed(1)} ms` +
            ` (${m.wall_ms_per_frame.toFixed(1)} ms wall/frame, update ${m.update_ms.toFixed(1)} ms)` +
            `${ok ? '' : '  ✗'}\n`,
        );
      }
      await page.close();
    }
    return { backend: got, size: `${width}x${height}`, rounds, perSpeed, maxSpeed, maxSpeedKeepingUp };
  } finally {
    await browser.close();
  }
}

const server = await startServer();
const results = [];
try {
  for (const b of backends) {
    process.stderr.write(`bench: ${b}…\n`);
    results.push(await bench(server.url, b));
  }
} finally {
  server.stop();
}
const sp = (x) => (x === null ? `none of ${speeds.join(', ')}` : `${x}×`);
const spread = (xs, d = 1) => `median ${median(xs).toFixed(d)} (${xs.map((x) => x.toFixed(d)).join(', ')})`;
console.log('');
for (const r of results) {
  const ref = r.rounds.map((x) => x.reference_ms);
  const app = r.rounds.map((x) => x.app.wall_ms_per_frame);
  const hidden = r.rounds.map((x) => x.noPlots.wall_ms_per_frame);
  const upd = r.rounds.map((x) => x.app.update_ms);
  const ratio = r.rounds.map((x) => x.ratio);
  const gpuRef = r.rounds.map((x) => x.reference.gpu_ms_per_frame);
  const gpuApp = r.rounds.map((x) => x.app.gpu_ms_per_frame);
  const gpuRatio = r.rounds.map((x) => x.gpu_ratio);
  console.log(`${r.backend} (${r.size}, ${r.rounds.length} rounds, ${seconds} s each):`);
  console.log(`  reference page (clear the canvas each frame): ${spread(ref)} ms/frame`);
  console.log(`  tuner at 1×, plots shown:                     ${spread(app)} ms/frame`);
  console.log(`  tuner at 1×, plots hidden:                    ${spread(hidden)} ms/frame`);
  console.log(`  the app's own update (simulation, layout):    ${spread(upd)} ms`);
  console.log(`  ratio tuner (plots shown) / reference:        ${spread(ratio, 2)}`);
  if (gpuRef.every(Number.isFinite)) {
    console.log(`  GPU process CPU per frame, reference / tuner: ${spread(gpuRef)} / ${spread(gpuApp)} ms`);
    console.log(`  ratio of GPU process CPU per frame:          ${spread(gpuRatio, 2)}`);
  }
  if (speeds.length) {
    console.log(`  max speed, achieved ≥ 0.95·x and frame_ms ≤ ${FRAME_BUDGET_MS} ms: ${sp(r.maxSpeed)}`);
    console.log(`  max speed, achieved ≥ 0.95·x (any frame time):   ${sp(r.maxSpeedKeepingUp)}`);
  }
}
if (jsonOut) fs.writeFileSync(jsonOut, JSON.stringify(results, null, 2));
