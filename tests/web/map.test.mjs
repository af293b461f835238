// Browser tests of the Robustness view (src/app/jobs/map.rs, src/app/ui/views/robustness.rs,
// web/job-workers.js) on both
// backends: the map fills in from Web Workers while the walker keeps walking, a real mouse click
// on a cell opens its run with the trace hash `biped run` gives, map_state() describes every
// cell, "Download results" equals `biped sweep`'s results.jsonl, the share link reproduces the
// map, and a worker that fails leaves a notice while the others finish the map.
//
// Run: node --test --test-concurrency=1 tests/web/map.test.mjs (after scripts/build-web.sh and
// `cargo build --release --bin biped`). BIPED_BACKENDS=webgl2 (or webgpu) limits the backends.

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { ARTIFACTS, BIPED_BIN, appUrl, cliRun, firstDifference, launch, sleep, startServer, assertLaunchedBackend } from './common.mjs';

const T_TEST = 300_000;
const T_READY = 120_000;
const T_MAP = 180_000;
const VIEWPORT = { width: 1280, height: 800 };
const BACKENDS = (process.env.BIPED_BACKENDS || 'webgpu,webgl2')
  .split(',')
  .map((s) => s.trim())
  .filter(Boolean);

/** 6 × 4 cells of 4-s walks on the paper's terrain: 24 runs. */
const SPEC = {
  axes: [
    { key: 'amp', lo: 0, hi: 0.025, n: 6 },
    { key: 'vdes', lo: 0.5, hi: 0.9, n: 4 },
  ],
  seeds: 1,
  duration: 4,
};

let server;
before(async () => {
  server = await startServer();
  fs.mkdirSync(ARTIFACTS, { recursive: true });
});
after(() => server?.stop());

/**
 * @param {import('playwright-core').Browser} browser
 * @param {string} [hash]
 * @param {{route?: (c: import('playwright-core').BrowserContext) => Promise<unknown>, init?: any}} [opts]
 */
async function openPage(browser, hash = '', { route = undefined, init = undefined } = {}) {
  const context = await browser.newContext({ viewport: VIEWPORT, deviceScaleFactor: 1 });
  if (route) await route(context);
  if (init) await context.addInitScript(init);
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(`console.error: ${m.text()}`);
  });
  page.on('pageerror', (e) => errors.push(`uncaught: ${e.message}`));
  await page.goto(appUrl(browser, server.url, hash), { waitUntil: 'load' });
  return { page, context, errors };
}

const state = async (page) => JSON.parse(await page.evaluate(() => window.biped.state()));
const mapState = async (page) => JSON.parse(await page.evaluate(() => window.biped.map_state()));

async function until(page, fn, arg, what, timeout = T_MAP) {
  try {
    await page.waitForFunction(fn, arg, { timeout, polling: 100 });
  } catch (e) {
    let s = '(no state)';
    try {
      s = await page.evaluate(() => {
        const m = JSON.parse(window.biped.map_state());
        return JSON.stringify({ done: m.done, total: m.total, notices: m.notices, workers: m.workers, state: JSON.parse(window.biped.state()) });
      });
    } catch {
      // the page is gone
    }
    throw new Error(`timed out waiting for ${what}: ${e.message.split('\n')[0]}\n${s}`);
  }
}

async function waitReady(page) {
  await until(page, () => window.biped.ready() || window.biped.failure() !== null, null, 'the first frame', T_READY);
  assert.equal(await page.evaluate(() => window.biped.failure()), null);
  await assertLaunchedBackend(page);
}

const mapDone = (page) =>
  until(page, () => {
    const m = JSON.parse(window.biped.map_state());
    return m.total > 0 && m.done === m.total && !m.running;
  }, null, 'the map to complete');

/** `biped sweep` of the map's own (self-contained) definition: its results.jsonl. */
function cliSweep(spec) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'biped-map-'));
  try {
    const args = ['sweep', '--preset', spec.preset, '--duration', String(spec.duration), '--tolerance', String(spec.tolerance)];
    for (const a of spec.axes) {
      const v = a.values ? a.values.join(',') : `${a.lo}:${a.hi}:${a.n}${a.scale ? `:${a.scale}` : ''}`;
      args.push('--axis', `${a.key}=${v}`);
    }
    if (spec.seeds !== undefined) args.push('--seeds', Array.isArray(spec.seeds) ? spec.seeds.join(',') : String(spec.seeds));
    execFileSync(BIPED_BIN, [...args, '--out', dir], { encoding: 'utf8' });
    return fs.readFileSync(path.join(dir, 'results.jsonl'), 'utf8');
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
}

for (const backend of BACKENDS) {
  describe(`robustness map, ${backend}`, { timeout: 30 * 60_000 }, () => {
    let browser;
    let main;
    before(async () => {
      browser = await launch(backend);
      main = await openPage(browser);
      await waitReady(main.page);
    });
    after(async () => {
      await browser?.close();
    });

    test('the map fills in from workers while the walker keeps walking', { timeout: T_TEST }, async () => {
      const page = main.page;
      await sleep(1500);
      const s0 = await state(page);
      const refused = await page.evaluate((spec) => window.biped.map(JSON.stringify(spec)), SPEC);
      assert.equal(refused, '');
      const seen = new Set();
      const t0 = Date.now();
      let m;
      do {
        await sleep(100);
        m = await mapState(page);
        seen.add(m.done);
      } while ((m.done < m.total || m.total === 0) && Date.now() - t0 < T_MAP);
      await mapDone(page);
      const s1 = await state(page);
      m = await mapState(page);
      assert.equal(m.total, 24);
      assert.equal(m.cells.length, 24);
      const partial = [...seen].filter((d) => d > 0 && d < m.total);
      assert.ok(partial.length >= 1, `cells should fill in one by one; done values seen: ${[...seen].join(',')}`);
      const workers = await page.evaluate(() => window.biped.map_pool());
      const cores = await page.evaluate(() => navigator.hardwareConcurrency);
      assert.equal(workers.workers, cores, 'one worker per core');
      assert.equal(workers.run_ms.length, 24, 'every run came from a worker');
      assert.ok(s1.time_s > s0.time_s + 0.2, `the walker kept walking: ${s0.time_s} -> ${s1.time_s}`);
      assert.ok(s1.frames >= s0.frames + 2, `frames went on: ${s0.frames} -> ${s1.frames}`);
      assert.deepEqual(m.notices, []);
      fs.writeFileSync(path.join(ARTIFACTS, `map-${backend}.png`), await page.screenshot());
    });

    test('map_state() describes every cell; Download results equals biped sweep', { timeout: T_TEST }, async () => {
      const page = main.page;
      const m = await mapState(page);
      for (const c of m.cells) {
        assert.equal(c.complete, true);
        assert.deepEqual(Object.keys(c.axes), ['amp', 'vdes']);
        assert.equal(typeof c.success, 'number');
        for (const k of ['success', 'msm_error', 'peak_fy', 'torso', 'rebounds', 'distance', 'time_to_fall']) {
          assert.ok(k in c.metrics, `metric ${k} in ${JSON.stringify(c.metrics)}`);
        }
        assert.match(c.trace_hash, /^[0-9a-f]{16}$/);
        assert.match(c.link, /until=4/);
      }
      assert.equal(m.cells[7].axes.amp, 0.005);
      assert.equal(m.cells[7].axes.vdes, 0.9);
      // A cell's hash is the one biped run gives for its link.
      const c = m.cells[9];
      assert.equal(cliRun(c.link).trace_hash, c.trace_hash, `cell 9 (${c.link})`);
      const got = await page.evaluate(() => window.biped.map_results());
      const want = cliSweep(m.spec);
      const diff = firstDifference(got, want);
      assert.equal(diff, null, diff ?? '');
    });

    test('a click on a cell opens its run with the CLI trace hash', { timeout: T_TEST }, async () => {
      const page = main.page;
      const m = await mapState(page);
      const c = m.cells[14];
      assert.ok(c.rect, 'the cell was drawn');
      const [x, y, w, h] = c.rect;
      await page.mouse.move(x + w / 2, y + h / 2);
      await sleep(400);
      await page.mouse.click(x + w / 2, y + h / 2);
      await until(page, (link) => JSON.parse(window.biped.state()).preset === link, c.link, `the cell's link (${c.link}) to open`);
      await page.evaluate(() => window.biped.speed(5));
      await until(page, () => JSON.parse(window.biped.state()).at_until === true, null, 'the run to reach its stop time');
      const s = await state(page);
      assert.equal(s.trace_hash, c.trace_hash, 'the main view gives the cell hash');
      assert.equal(s.trace_hash, cliRun(c.link).trace_hash, 'and biped run the same');
      // Opening a cell leaves the map as it was.
      await sleep(800);
      const m2 = await mapState(page);
      assert.equal(m2.fingerprint, m.fingerprint);
      assert.equal(m2.done, m2.total);
    });

    if (backend === BACKENDS[0]) {
      test('the share link reproduces the map', { timeout: T_TEST }, async () => {
        const link = await main.page.evaluate(() => window.biped.link());
        assert.match(link, /&map=amp=0:0\.025:6;vdes=0\.5:0\.9:4;seeds=1;duration=4/);
        const m = await mapState(main.page);
        const hash = link.split('#')[1];
        const other = await openPage(browser, hash);
        await waitReady(other.page);
        await mapDone(other.page);
        const m2 = await mapState(other.page);
        assert.equal(m2.fingerprint, m.fingerprint);
        assert.deepEqual(m2.cells.map((c) => c.trace_hash), m.cells.map((c) => c.trace_hash));
        assert.deepEqual(other.errors, []);
        await other.context.close();
      });

      test('an edit restarts the map (debounced), and a failing worker leaves a notice', { timeout: T_TEST }, async () => {
        // Two workers whatever the machine; the second cannot load its script.
        const failing = await openPage(browser, '', {
          init: () => Object.defineProperty(Navigator.prototype, 'hardwareConcurrency', { get: () => 2 }),
          route: (ctx) =>
            ctx.route(/job-worker\.js\?w=1$/, (r) => r.fulfill({ status: 200, contentType: 'text/javascript', body: 'this is not javascript (' })),
        });
        const { page } = failing;
        await waitReady(page);
        assert.equal(await page.evaluate((spec) => window.biped.map(JSON.stringify(spec)), { ...SPEC, duration: 2 }), '');
        await mapDone(page);
        let m = await mapState(page);
        assert.equal(m.done, 24, 'the other worker finished the map');
        assert.equal(m.workers, 1);
        assert.ok(m.notices.some((n) => /worker 1 failed/.test(n)), `notice: ${JSON.stringify(m.notices)}`);
        const fp = m.fingerprint;
        // A gain change makes a new map: the old work is dropped, the new one completes.
        assert.equal(await page.evaluate(() => window.biped.set('kv', '0.9')), '');
        await until(page, (old) => {
          const s = JSON.parse(window.biped.map_state());
          return s.fingerprint !== old && s.done === s.total && !s.running;
        }, fp, 'the map of kv = 0.9');
        m = await mapState(page);
        assert.match(m.spec.preset, /kv=0\.9/);
        assert.match(m.cells[0].link, /kv=0\.9/);
        await failing.context.close();
      });
    }

    test('no console errors or uncaught exceptions', () => {
      assert.deepEqual(main.errors, []);
    });
  });
}
