// Browser tests of the tuner's analyses on both backends: the push test (src/app/push_test.rs)
// runs its searches in the robustness view's Web Workers, draws its bars and gives the numbers
// `biped push-recovery` gives; the live return map (src/app/return_map.rs) fills in step by step
// beside the phase plane and marks the fixed point `biped stability` finds, and says there is
// none on rough terrain.
//
// Run: node --test --test-concurrency=1 tests/web/analysis.test.mjs (after scripts/build-web.sh
// and `cargo build --release --bin biped`). BIPED_BACKENDS=webgl2 (or webgpu) limits the backends.

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { ARTIFACTS, BIPED_BIN, appUrl, cliRun, colourStats, decodePng, launch, sleep, startServer, assertLaunchedBackend } from './common.mjs';

const T_TEST = 400_000;
const T_READY = 120_000;
const T_JOB = 300_000;
const VIEWPORT = { width: 1280, height: 800 };
const BACKENDS = (process.env.BIPED_BACKENDS || 'webgpu,webgl2')
  .split(',')
  .map((s) => s.trim())
  .filter(Boolean);

/** A small push test: 2 phases of the 4th step, 4 s of walking after each push, 2 N·s. */
const PUSH = { phases: 2, settle_steps: 4, walk_after_s: 4, settled_window_s: 2, resolution_ns: 2 };
const PUSH_ARGS = ['--phases', '2', '--settle-steps', '4', '--walk-after', '4', '--settled-window', '2', '--resolution', '2'];
const FLAT = 'v=1&preset=flat';

let server;
before(async () => {
  server = await startServer();
  fs.mkdirSync(ARTIFACTS, { recursive: true });
});
after(() => server?.stop());

async function openPage(browser, hash) {
  const context = await browser.newContext({ viewport: VIEWPORT, deviceScaleFactor: 1 });
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(`console.error: ${m.text()}`);
  });
  page.on('pageerror', (e) => errors.push(`uncaught: ${e.message}`));
  await page.goto(appUrl(browser, server.url, hash), { waitUntil: 'load' });
  return { page, context, errors };
}

const json = async (page, f) => JSON.parse(await page.evaluate(f));
const state = (page) => json(page, () => window.biped.state());
const pushState = (page) => json(page, () => window.biped.push_state());
const mapState = (page) => json(page, () => window.biped.return_map_state());

async function until(page, fn, arg, what, timeout = T_JOB) {
  try {
    await page.waitForFunction(fn, arg, { timeout, polling: 200 });
  } catch (e) {
    let s = '(no state)';
    try {
      s = await page.evaluate(() => JSON.stringify({ push: JSON.parse(window.biped.push_state()), map: JSON.parse(window.biped.return_map_state()), state: JSON.parse(window.biped.state()) }));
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

function cli(args) {
  return JSON.parse(execFileSync(BIPED_BIN, args, { encoding: 'utf8' }));
}

/** Pixels of `rect` in a screenshot that are not the plot's white background. */
async function drawnPixels(page, rect) {
  const img = await decodePng(await page.screenshot());
  const [x0, y0, x1, y1] = rect.map(Math.round);
  const s = colourStats(img, { x: x0, y: y0, width: x1 - x0, height: y1 - y0 });
  return s;
}

for (const backend of BACKENDS) {
  describe(`analyses in the tuner, ${backend}`, { timeout: 40 * 60_000 }, () => {
    let browser;
    let main;
    before(async () => {
      browser = await launch(backend);
      main = await openPage(browser, FLAT);
      await waitReady(main.page);
    });
    after(async () => {
      await browser?.close();
    });

    test('the live return map fills in step by step and marks the fixed point biped stability finds', { timeout: T_TEST }, async () => {
      const page = main.page;
      await page.evaluate(() => window.biped.speed(10));
      await until(page, () => {
        const m = JSON.parse(window.biped.return_map_state());
        return m.status === 'found' && m.pairs.length >= 8;
      }, null, 'the fixed point and eight pairs of steps');
      const m1 = await mapState(page);
      // Points keep coming, a pair per step (a condition, not a sleep: a loaded machine walks
      // fewer steps a second); 60 pairs is the map's cap.
      await until(page, (n) => {
        const m = JSON.parse(window.biped.return_map_state());
        return m.pairs.length > n || m.pairs.length === 60;
      }, m1.pairs.length, 'a new pair of steps');
      const m2 = await mapState(page);
      assert.ok(m2.pairs.length > m1.pairs.length || m2.pairs.length === 60, `a point per step: ${m1.pairs.length} -> ${m2.pairs.length}`);
      const want = cli(['stability', '--preset', FLAT]);
      assert.equal(m2.fixed_point.msm_speed_mps, want.fixed_point.msm_speed_mps, 'the CLI fixed point, bit for bit');
      assert.equal(m2.fixed_point.spectral_radius, want.spectral_radius);
      // The pairs are the walk's own MSM speeds: consecutive, near the fixed point once settled.
      for (let i = 1; i < m2.pairs.length; i++) assert.equal(m2.pairs[i][0], m2.pairs[i - 1][1]);
      const last = m2.pairs[m2.pairs.length - 1];
      assert.ok(Math.abs(last[1] - want.fixed_point.msm_speed_mps) < 0.02, `${last} vs ${want.fixed_point.msm_speed_mps}`);
      assert.ok(m2.rect, 'the plot was drawn');
      const px = await drawnPixels(page, m2.rect);
      assert.ok(px.distinct > 8 && px.dominant < 0.99, `the return map shows something: ${JSON.stringify(px)}`);
      fs.writeFileSync(path.join(ARTIFACTS, `return-map-${backend}.png`), await page.screenshot());
    });

    test('the push test runs in the workers, draws its bars and equals biped push-recovery', { timeout: T_TEST }, async () => {
      const page = main.page;
      await page.evaluate(() => window.biped.speed(1));
      const s0 = await state(page);
      // Progress is watched in the page (every millisecond): the searches can all finish between
      // two polls from here on a quiet machine.
      assert.equal(await page.evaluate((o) => {
        const why = window.biped.push_test(o);
        const seen = new Set();
        /** @type {any} */ (window).__pushSeen = seen;
        const iv = setInterval(() => {
          const d = JSON.parse(window.biped.push_state()).done;
          seen.add(d);
          if (d >= 4) clearInterval(iv);
        }, 1);
        return why;
      }, PUSH), '');
      const t0 = Date.now();
      let p;
      do {
        await sleep(250);
        p = await pushState(page);
      } while ((p.running || p.done < p.total) && Date.now() - t0 < T_JOB);
      const seen = new Set(await page.evaluate(() => [.../** @type {any} */ (window).__pushSeen]));
      assert.equal(p.total, 4);
      assert.equal(p.done, 4);
      assert.deepEqual(p.notices, []);
      // The bars fill in as searches finish: some state short of all four was seen.
      assert.ok([...seen].some((d) => d < 4), `the test was only ever seen done: ${[...seen]}`);
      assert.ok(seen.has(4));
      // The walker walks on beside the workers (the searches may end before a frame has
      // advanced it by much: wait for it rather than sample once).
      await until(page, (t) => JSON.parse(window.biped.state()).time_s > t + 0.2, s0.time_s, 'the walker to keep walking');
      const want = cli(['push-recovery', '--preset', FLAT, ...PUSH_ARGS]);
      assert.equal(p.mass_kg, want.mass_kg);
      assert.equal(p.phases.length, 2);
      for (let i = 0; i < 2; i++) {
        for (const k of ['phase', 'time_s', 'max_forward_ns', 'max_backward_ns', 'steps_to_recover']) {
          assert.equal(p.phases[i][k], want.phases[i][k], `phase ${i} ${k}`);
        }
        assert.equal(p.phases[i].link_forward, want.phases[i].forward.link_survived);
      }
      // The searches can end before the next frame draws the window (SwiftShader under load).
      await until(page, () => JSON.parse(window.biped.push_state()).rect != null, null, 'the push test window to be drawn');
      p = await pushState(page);
      assert.ok(p.rect, 'the chart was drawn');
      const px = await drawnPixels(page, p.rect);
      assert.ok(px.distinct > 8 && px.dominant < 0.99, `the bars show: ${JSON.stringify(px)}`);
      fs.writeFileSync(path.join(ARTIFACTS, `push-test-${backend}.png`), await page.screenshot());
      // The run of a bar opens in the main view and replays to the CLI's hash.
      assert.equal(await page.evaluate(() => window.biped.push_open(1, true)), '');
      const link = p.phases[1].link_backward;
      await until(page, (l) => JSON.parse(window.biped.state()).preset === l, link, 'the backward push of phase 1 to open');
      await page.evaluate(() => window.biped.speed(10));
      await until(page, () => JSON.parse(window.biped.state()).at_until === true, null, 'the pushed run to reach its stop time');
      const s = await state(page);
      assert.equal(s.fell, false);
      assert.match(link, /&e=[0-9.]+:push=-[0-9.]+,0,0\.1/);
      // The opened run is the link's, push included (a view that dropped the push differs).
      assert.equal(s.trace_hash, cliRun(link).trace_hash, 'the run of the bar is its link, with its push');
      assert.notEqual(s.trace_hash, cliRun(link.replace(/&e=[^&]*/g, '')).trace_hash, 'and the push changes the walk');
      assert.notEqual(await page.evaluate(() => window.biped.push_open(7, false)), '');
    });

    test('on rough terrain the return map says there is no fixed point', { timeout: T_TEST }, async () => {
      const page = main.page;
      await page.evaluate(() => window.biped.open('v=1&preset=paper'));
      await until(page, () => JSON.parse(window.biped.return_map_state()).status === 'rough', null, 'the rough-terrain status');
      const m = await mapState(page);
      assert.equal(m.fixed_point, null);
      assert.match(m.note, /no fixed point/);
      // Settings that cannot be tested are refused at once, with the reason.
      assert.match(await page.evaluate(() => window.biped.push_test({ phases: 0 })), /phases/);
      // A walk that cannot be pushed (it falls before the step pushed): the test stops with
      // the reason, not a hang.
      await page.evaluate(() => window.biped.open('v=1&preset=flat&mu=0.05'));
      assert.equal(await page.evaluate(() => window.biped.push_test({ phases: 1 })), '');
      await until(page, () => {
        const p = JSON.parse(window.biped.push_state());
        return !p.running && p.notices.length > 0;
      }, null, 'the push test to stop with a notice');
      const refused = await pushState(page);
      assert.match(refused.notices.join(' '), /falls before step/, JSON.stringify(refused.notices));
      assert.equal(refused.done, 0);
    });

    test('a map with tied keys (the ground study in the tuner) equals biped sweep --tie', { timeout: T_TEST }, async () => {
      const page = main.page;
      const spec = { axes: [{ key: 'kn', lo: 1e6, hi: 1e7, n: 2 }, { key: 'dn', values: [10000, 30000] }], ties: [{ key: 'kt', to: 'kn' }, { key: 'dtan', to: 'dn' }], duration: 2 };
      assert.equal(await page.evaluate((sp) => window.biped.map(JSON.stringify(sp)), spec), '');
      await until(page, () => {
        const m = JSON.parse(window.biped.map_state());
        return m.total === 4 && m.done === 4 && !m.running;
      }, null, 'the tied map to complete');
      const m = JSON.parse(await page.evaluate(() => window.biped.map_state()));
      assert.match(m.cells[0].link, /kn=1000000&dn=10000&kt=1000000&dtan=10000/);
      const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'biped-tie-'));
      try {
        execFileSync(BIPED_BIN, ['sweep', '--preset', m.spec.preset, '--duration', '2', '--axis', 'kn=1e6:1e7:2', '--axis', 'dn=10000,30000', '--tie', 'kt=kn', '--tie', 'dtan=dn', '--out', dir]);
        assert.equal(await page.evaluate(() => window.biped.map_results()), fs.readFileSync(path.join(dir, 'results.jsonl'), 'utf8'));
      } finally {
        fs.rmSync(dir, { recursive: true, force: true });
      }
      assert.match(await page.evaluate(() => window.biped.map(JSON.stringify({ axes: [{ key: 'kn', values: [1000000] }], ties: [{ key: 'kt', to: 'kt' }] }))), /itself/);
    });

    test('no console errors or uncaught exceptions', () => {
      assert.deepEqual(main.errors, []);
    });
  });
}
