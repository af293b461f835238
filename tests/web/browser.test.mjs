// Browser tests of the built site (dist/) in headless Chromium (system package, driven by
// playwright-core), on both backends the app can draw with: WebGPU and the WebGL2 fallback,
// each on SwiftShader. Plus the share-link behaviour and the pages a user sees when the browser
// cannot run the app.
//
// Run: node --test --test-concurrency=1 tests/web/browser.test.mjs (after scripts/build-web.sh
// and `cargo build --release --bin biped`). Screenshots go to artifacts/.
// BIPED_BACKENDS=webgl2 (or webgpu) limits the backends.

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import {
  ARTIFACTS,
  changedPixels,
  cliCsv,
  cliRun,
  colourStats,
  decodePng,
  firstDifference,
  launch,
  openApp,
  sleep,
  startServer,
  assertLaunchedBackend,
} from './common.mjs';

/** SwiftShader is slow (first frame 1–2 s, frames of 100 ms and more): generous timeouts. */
const T_TEST = 300_000;
const T_READY = 120_000;
const T_WALK = 150_000;
const VIEWPORT = { width: 1280, height: 800 };

const BACKENDS = (process.env.BIPED_BACKENDS || 'webgpu,webgl2')
  .split(',')
  .map((s) => s.trim())
  .filter(Boolean);
/** The backend the share-link tests run on (one is enough). */
const LINK_BACKEND = BACKENDS.includes('webgl2') ? 'webgl2' : BACKENDS[0];

let server;
before(async () => {
  server = await startServer();
  fs.mkdirSync(ARTIFACTS, { recursive: true });
});
after(() => server?.stop());

/** A fresh context and page at the site (with HASH), recording every error it reports. */
/**
 * @param {import('playwright-core').Browser} browser
 * @param {string} [hash]
 * @param {{route?: (c: import('playwright-core').BrowserContext) => Promise<unknown>}} [opts]
 */
const openPage = (browser, hash = '', opts = {}) => openApp(browser, server.url, hash, { viewport: VIEWPORT, route: opts.route });

const state = async (page) => JSON.parse(await page.evaluate(() => window.biped.state()));

/** Waits until FN (run in the page) is true; on timeout says what the app's state was. */
async function until(page, fn, arg, what, timeout = T_WALK) {
  try {
    await page.waitForFunction(fn, arg, { timeout, polling: 250 });
  } catch (e) {
    let s = '(no state)';
    try {
      s = await page.evaluate(() => [window.biped.state(), JSON.stringify(window.biped.failure())].join(' failure='));
    } catch {
      // the page is gone
    }
    throw new Error(`timed out waiting for ${what}: ${e.message.split('\n')[0]}\nstate: ${s}`);
  }
}

/** Waits for the first frame; fails at once with the page's message if it could not start. */
async function waitReady(page) {
  await until(page, () => window.biped.ready() || window.biped.failure() !== null, null, 'the first frame', T_READY);
  const failure = await page.evaluate(() => window.biped.failure());
  assert.equal(failure, null, `the page could not start: ${JSON.stringify(failure)}`);
  await assertLaunchedBackend(page);
}

async function visibleText(page, selector) {
  const el = page.locator(selector);
  if (!(await el.isVisible())) return '';
  return el.innerText();
}

/** Runs the loaded link to its `until` (at 5× to save time: speed does not change the walk). */
async function runToUntil(page) {
  await page.evaluate(() => window.biped.speed(5));
  await until(page, () => JSON.parse(window.biped.state()).at_until === true, null, 'the stop time (at_until)');
  return state(page);
}

for (const backend of BACKENDS) {
  describe(`${backend} backend`, { timeout: 30 * 60_000 }, () => {
    let browser;
    let main;
    before(async () => {
      browser = await launch(backend);
      main = await openPage(browser);
    });
    after(async () => {
      await browser?.close();
    });

    test('loads and draws its first frame', { timeout: T_TEST }, async () => {
      await waitReady(main.page);
      const s = await state(main.page);
      assert.equal(s.ready, true);
      assert.equal(s.backend, backend, `the app runs on ${s.backend}`);
      // The page hides the loading message on the animation frame after ready(): wait for it.
      await main.page.locator('#biped-loading').waitFor({ state: 'hidden', timeout: 10_000 });
      assert.equal(await main.page.locator('#biped-loading').isVisible(), false, 'the loading message is gone');
      assert.equal(await main.page.locator('#biped-error').isVisible(), false, 'no error box');
    });

    test('the walker walks', { timeout: T_TEST }, async () => {
      const s0 = await state(main.page);
      await until(
        main.page,
        (t0) => {
          const s = JSON.parse(window.biped.state());
          return s.time_s > t0 + 1.0 && s.steps > 0;
        },
        s0.time_s,
        'time_s to advance by 1 s with steps > 0',
      );
      const s1 = await state(main.page);
      assert.ok(s1.time_s > s0.time_s, `time_s ${s0.time_s} -> ${s1.time_s}`);
      assert.ok(s1.steps > 0, `steps ${s1.steps}`);
      assert.equal(s1.fell, false, `fell: ${s1.fall_reason}`);
      assert.ok(s1.frames > 1);
    });

    test('the canvas is drawn, and the scene moves', { timeout: T_TEST }, async () => {
      const page = main.page;
      const png = await page.screenshot();
      fs.writeFileSync(path.join(ARTIFACTS, `${backend}.png`), png);
      const img = await decodePng(png);
      const all = colourStats(img);
      assert.ok(all.distinct >= 64, `only ${all.distinct} distinct colours: blank canvas?`);
      assert.ok(all.dominant < 0.9, `one colour covers ${(all.dominant * 100).toFixed(1)} % of the page`);

      // The walker (the wgpu paint callback) stays near the middle of the scene while the ground
      // scrolls under it: with the plots hidden, the middle of the window changes over time.
      await page.evaluate(() => {
        window.biped.plots(false);
        window.biped.reset();
      });
      // A first picture once the restarted walk runs, then pictures until the scene has moved
      // (a condition, not a sleep: a loaded machine draws fewer frames a second).
      await until(page, () => JSON.parse(window.biped.state()).time_s > 0.2, null, 'the walk to start');
      const a = await decodePng(await page.screenshot());
      const scene = { x: VIEWPORT.width * 0.3, y: VIEWPORT.height * 0.2, width: VIEWPORT.width * 0.4, height: VIEWPORT.height * 0.75 };
      let b = a;
      let moved = 0;
      let bPng = null;
      const tMove = Date.now();
      while (moved < 200 && Date.now() - tMove < 60_000) {
        await until(page, (t) => JSON.parse(window.biped.state()).time_s > t + 0.3, (await state(page)).time_s, 'the walk to go on');
        bPng = await page.screenshot();
        b = await decodePng(bPng);
        moved = changedPixels(a, b, scene);
      }
      fs.writeFileSync(path.join(ARTIFACTS, `${backend}-scene.png`), bPng);
      const st = colourStats(b, scene);
      assert.ok(st.distinct >= 8, `the scene has ${st.distinct} colours`);
      assert.ok(moved >= 200, `only ${moved} pixels of the scene changed in a minute of walking`);
      await page.evaluate(() => window.biped.plots(true));
    });

    test('a share link stops at until with the native hash; a gain changes the run', { timeout: T_TEST }, async () => {
      const page = main.page;
      const link = 'v=1&preset=paper&until=2';
      await page.evaluate((l) => window.biped.open(l), link);
      const s1 = await runToUntil(page);
      assert.equal(s1.trace_hash, cliRun(link).trace_hash, 'trace hash at until=2 vs biped run');
      assert.ok(Math.abs(s1.time_s - 2) < 0.01, `stopped at ${s1.time_s}`);
      assert.deepEqual(s1.notices, []);

      const refused = await page.evaluate(() => window.biped.set('kv', '0.9'));
      assert.equal(refused, '', `set('kv', '0.9') was refused: ${refused}`);
      await page.evaluate(() => window.biped.reset());
      const s2 = await runToUntil(page);
      assert.match(s2.preset, /(^|&)kv=0\.9(&|$)/);
      assert.notEqual(s2.trace_hash, s1.trace_hash, 'kv = 0.9 gives another walk');
      assert.equal(s2.trace_hash, cliRun('v=1&preset=paper&kv=0.9&until=2').trace_hash, 'and the one biped run gives');

      const refusedBad = await page.evaluate(() => window.biped.set('kv', 'abc'));
      assert.notEqual(refusedBad, '', 'a bad value is refused');
    });

    describe('experiments: poke, scrub, fork, compare', () => {
      // Two pages starting at once on SwiftShader can starve one of them: let the main page
      // finish its start first (it has when the tests above ran).
      before(async () => {
        await waitReady(main.page);
      });

      test('poke the torso with the mouse, scrub back, change K_v there, pin and compare; the link replays in a fresh tab and in biped run', { timeout: 2 * T_TEST }, async () => {
        const { page, context, errors } = await openPage(browser, 'v=1&preset=paper&until=6');
        await waitReady(page);
        // Walk a little over a second, then pause so the torso holds still under the mouse.
        await until(page, () => JSON.parse(window.biped.state()).time_s > 1.2, null, 'the walk to reach 1.2 s');
        await page.evaluate(() => window.biped.play(false));
        await sleep(1200); // the camera settles on the hip
        const box = await page.locator('#biped-canvas').boundingBox();
        const s0 = await state(page);
        assert.ok(Array.isArray(s0.torso_px), `torso_px: ${JSON.stringify(s0.torso_px)}`);
        const [tx, ty] = [box.x + s0.torso_px[0], box.y + s0.torso_px[1]];
        // Real mouse events: press on the torso, drag forward, play while holding, release.
        await page.mouse.move(tx, ty);
        await page.mouse.down();
        await page.mouse.move(tx + 12, ty, { steps: 3 });
        await until(page, () => JSON.parse(window.biped.state()).pulling === true, null, 'the pull to start');
        // The pull began at the paused time: its first push is there (read before playing on,
        // or a frame may already have advanced the walk).
        const tPoke = (await state(page)).time_s;
        await page.evaluate(() => window.biped.play(true));
        for (let i = 0; i < 6; i++) {
          await page.mouse.move(tx + 30 + 4 * i, ty - 5, { steps: 2 });
          await sleep(150);
        }
        await until(page, (t) => JSON.parse(window.biped.state()).time_s > t + 0.3, tPoke, 'the walk to go on under the pull');
        await page.mouse.up();
        await until(page, () => JSON.parse(window.biped.state()).pulling === false, null, 'the pull to end');
        const pushes = JSON.parse(await page.evaluate(() => window.biped.events())).filter((e) => e.kind === 'push');
        assert.ok(pushes.length >= 3, `the pull was recorded as pushes: ${JSON.stringify(pushes)}`);
        assert.ok(pushes.every((p) => p.duration === 0.05 && p.time >= tPoke - 0.01), JSON.stringify(pushes));
        assert.ok(pushes.some((p) => p.impulse[0] > 0), 'a forward pull pushes forward');
        // It recovers or falls: run to the stop time (or the fall).
        await page.evaluate(() => window.biped.speed(5));
        await until(page, () => { const s = JSON.parse(window.biped.state()); return s.at_until || s.fell; }, null, 'the stop time or a fall');
        const poked = await state(page);
        assert.equal(poked.trace_hash, cliRun(poked.preset).trace_hash, 'the poked run is its link');
        fs.writeFileSync(path.join(ARTIFACTS, `${backend}-poked.png`), await page.screenshot());

        // Pin it as A; scrub back to before the poke: the state there is the unpoked walk's.
        assert.equal(await page.evaluate(() => window.biped.pin()), '');
        const tBack = Math.round((pushes[0].time - 0.3) * 1000) / 1000;
        await page.evaluate((t) => window.biped.seek(t), tBack);
        const back = await state(page);
        assert.equal(back.scrubbed, true);
        assert.ok(Math.abs(back.view_time_s - tBack) < 1e-6, `viewing ${back.view_time_s}, asked ${tBack}`);
        assert.equal(back.view_trace_hash, cliRun(`v=1&preset=paper&until=${tBack}`).trace_hash, 'the scrubbed state is the run at that time');
        // Fork there and change K_v: an event at that time, the poke after it dropped.
        await page.evaluate(() => window.biped.fork(true));
        assert.equal((await state(page)).fork_armed, true);
        assert.equal(await page.evaluate(() => window.biped.set('kv', '1.2')), '');
        const forked = await state(page);
        assert.equal(forked.scrubbed, false);
        assert.ok(Math.abs(forked.forked_at_s - tBack) < 1e-6, `forked at ${forked.forked_at_s}`);
        assert.deepEqual(forked.events.map((e) => e.text), [`${tBack}:kv=1.2`]);
        assert.match(forked.preset, /&a=/, 'the link carries run A');
        // Play on to the stop time; the comparison is complete when A has reached its own.
        await page.evaluate(() => window.biped.play(true));
        await until(page, () => { const s = JSON.parse(window.biped.state()); return (s.at_until || s.fell) && s.pinned_done; }, null, 'B at its stop time and A simulated');
        const b = await state(page);
        const table = JSON.parse(await page.evaluate(() => window.biped.compare()));
        assert.ok(table && table.rows.length >= 8, JSON.stringify(table));
        assert.deepEqual(b.compare, table);
        assert.ok(Math.abs(table.window_s - 6) < 1e-9, `both runs over 0 … 6 s, not ${table.window_s}`);
        const { window_s: _w, ...cliTable } = table;
        assert.equal(table.a_trace_hash, poked.trace_hash, 'A is the poked run');
        assert.equal(table.b_trace_hash, b.trace_hash);
        fs.writeFileSync(path.join(ARTIFACTS, `${backend}-compare.png`), await page.screenshot());

        // Copy link → biped run gives the same runs and table ...
        const link = await page.evaluate(() => window.biped.link());
        const cli = cliRun(link);
        assert.equal(cli.b.trace_hash, b.trace_hash);
        assert.equal(cli.a.trace_hash, poked.trace_hash);
        assert.deepEqual(cli.compare, cliTable);
        assert.deepEqual(errors, []);
        await context.close();
        // ... and so does a fresh tab.
        const fresh = await openPage(browser, link.split('#')[1]);
        await waitReady(fresh.page);
        await fresh.page.evaluate(() => window.biped.speed(5));
        await until(fresh.page, () => { const s = JSON.parse(window.biped.state()); return (s.at_until || s.fell) && s.pinned_done; }, null, 'the fresh tab to finish both runs');
        const f = await state(fresh.page);
        assert.deepEqual(f.notices, []);
        assert.equal(f.trace_hash, b.trace_hash);
        assert.deepEqual(JSON.parse(await fresh.page.evaluate(() => window.biped.compare())), table);
        assert.deepEqual(fresh.errors, []);
        await fresh.context.close();
      });

      test('timeline: seek, ← / → / Home, a push at a past time forks; events() and push() through the JS API', { timeout: T_TEST }, async () => {
        const { page, context, errors } = await openPage(browser, 'v=1&preset=flat&until=2.5');
        await waitReady(page);
        const end = await runToUntil(page);
        const ms = await page.evaluate(() => window.biped.seek(1.234));
        assert.ok(ms >= 0, `seek took ${ms} ms`);
        let s = await state(page);
        assert.ok(Math.abs(s.view_time_s - 1.234) < 1e-6, `${s.view_time_s}`);
        assert.equal(s.view_trace_hash, cliRun('v=1&preset=flat&until=1.234').trace_hash);
        assert.equal(s.trace_hash, end.trace_hash, 'seeking changes nothing of the run');
        // Keys (focus the canvas on the sky first: a click there starts no pull).
        const box = await page.locator('#biped-canvas').boundingBox();
        await page.mouse.click(box.x + box.width * 0.55, box.y + 140);
        await page.keyboard.press('ArrowLeft');
        await until(page, () => Math.abs(JSON.parse(window.biped.state()).view_time_s - 1.233) < 1e-6, null, '← to step back one sample');
        await page.keyboard.press('ArrowRight');
        await until(page, () => Math.abs(JSON.parse(window.biped.state()).view_time_s - 1.234) < 1e-6, null, '→ to step forward one sample');
        await page.keyboard.press('Home');
        await until(page, () => JSON.parse(window.biped.state()).view_time_s === 0, null, 'Home to go to the start');
        // A push at a past time forks the run there.
        await page.evaluate(() => window.biped.seek(1));
        assert.equal(await page.evaluate(() => window.biped.push(-15, 0, 0.1)), '');
        assert.match(await page.evaluate(() => window.biped.push(1e9, 0, 0.1)), /IX/);
        const ev = JSON.parse(await page.evaluate(() => window.biped.events()));
        assert.deepEqual(ev, [{ time: 1, kind: 'push', impulse: [-15, 0], duration: 0.1, text: '1:push=-15,0,0.1' }]);
        s = await state(page);
        assert.equal(s.scrubbed, false);
        assert.ok(Math.abs(s.time_s - 1) < 1e-6, `the run goes on from the fork (${s.time_s})`);
        assert.ok(s.compare, 'the old run is kept as A');
        await page.evaluate(() => window.biped.play(true));
        const done = await runToUntil(page);
        assert.equal(done.trace_hash, cliRun(done.preset).b.trace_hash);
        assert.deepEqual(errors, []);
        await context.close();
      });
    });

    if (backend === LINK_BACKEND) {
      describe('share links', () => {
        test('#v=1&preset=paper&until=2 stops with the trace hash of biped run', { timeout: T_TEST }, async () => {
          const { page, context, errors } = await openPage(browser, 'v=1&preset=paper&until=2');
          await waitReady(page);
          const s = await runToUntil(page);
          assert.equal(s.trace_hash, cliRun('#v=1&preset=paper&until=2').trace_hash);
          assert.deepEqual(errors, []);
          await context.close();
        });

        test('a bad link opens anyway, with a notice per bad key', { timeout: T_TEST }, async () => {
          const { page, context, errors } = await openPage(browser, 'v=1&kv=abc&zz=1&kp=1e99&h1=NaN');
          await waitReady(page);
          const t0 = (await state(page)).time_s;
          await until(page, (t) => JSON.parse(window.biped.state()).time_s > t + 0.3, t0, 'the walk to run');
          const s = await state(page);
          const keys = s.notices.map((n) => n.key);
          for (const k of ['kv', 'zz', 'kp', 'h1']) {
            assert.ok(keys.includes(k), `no notice for ${k}: ${JSON.stringify(s.notices)}`);
          }
          assert.equal(await page.evaluate(() => window.biped.panicked()), false);
          assert.equal(await page.locator('#biped-error').isVisible(), false);
          assert.deepEqual(errors, []);
          await context.close();
        });

        test('a link that cannot run opens with a notice and the last good parameters', { timeout: T_TEST }, async () => {
          // F_des max below F_des min: each valid alone, not together. It once crashed the app,
          // and the crash came back on every reload because the URL kept the edit.
          const { page, context, errors } = await openPage(browser, 'v=1&preset=paper&fmax=100');
          await waitReady(page);
          const s = await state(page);
          const n = s.notices.find((x) => /fmin/.test(x.message) && /fmax/.test(x.message));
          assert.ok(n, `no notice naming fmin and fmax: ${JSON.stringify(s.notices)}`);
          assert.doesNotMatch(s.preset, /fmax=/, 'the last good F_des max is kept');
          const t0 = s.time_s;
          await until(page, (t) => JSON.parse(window.biped.state()).time_s > t + 0.3, t0, 'the walk to run');
          // The same edit in the running app is refused with a reason, and changes nothing.
          const refused = await page.evaluate(() => window.biped.set('fmax', '100'));
          assert.match(refused, /fmin/, `set('fmax', '100') should be refused naming fmin: '${refused}'`);
          assert.doesNotMatch((await state(page)).preset, /fmax=/);
          assert.equal(await page.evaluate(() => window.biped.panicked()), false);
          assert.equal(await page.locator('#biped-error').isVisible(), false);
          assert.deepEqual(errors, []);
          await context.close();
        });

        test('a fragment longer than 16 KiB is rejected with a notice', { timeout: T_TEST }, async () => {
          const long = `v=1&preset=flat&${'zz=1&'.repeat(3400)}kv=1`;
          assert.ok(long.length > 16384);
          const { page, context, errors } = await openPage(browser, long);
          await waitReady(page);
          const s = await state(page);
          assert.ok(
            s.notices.some((n) => /16384|longer/.test(n.message)),
            `no length notice: ${JSON.stringify(s.notices).slice(0, 500)}`,
          );
          assert.ok(s.notices.length < 5, 'rejected as a whole, not key by key');
          assert.doesNotMatch(s.preset, /preset=flat/, 'nothing of the link applied');
          assert.equal(await page.evaluate(() => window.biped.panicked()), false);
          assert.deepEqual(errors, []);
          await context.close();
        });

        test('back and forward move between presets', { timeout: T_TEST }, async () => {
          const { page, context, errors } = await openPage(browser, 'v=1&preset=flat');
          await waitReady(page);
          const a = (await state(page)).preset;
          assert.match(a, /preset=flat/);
          await page.evaluate(() => {
            location.hash = 'v=1&preset=rough-steps&seed=7';
          });
          await until(page, () => /preset=rough-steps/.test(JSON.parse(window.biped.state()).preset), null, 'preset B to load');
          const b = (await state(page)).preset;
          await page.evaluate(() => history.back());
          await until(page, (want) => JSON.parse(window.biped.state()).preset === want, a, `preset A (${a}) after history.back()`);
          await page.evaluate(() => history.forward());
          await until(page, (want) => JSON.parse(window.biped.state()).preset === want, b, `preset B (${b}) after history.forward()`);
          assert.deepEqual(errors, []);
          await context.close();
        });

        test('a panic in the app shows a readable message (simulated)', { timeout: T_TEST }, async () => {
          const { page, context } = await openPage(browser);
          await waitReady(page);
          // The page polls has_panicked() every 500 ms; make the handle report a panic.
          await page.evaluate(async () => {
            const m = await import(new URL('pkg/biped.js', location.href).href);
            m.WebHandle.prototype.has_panicked = () => true;
            m.WebHandle.prototype.panic_message = () => 'simulated panic for the test';
            m.WebHandle.prototype.panic_callstack = () => 'no stack';
          });
          await page.locator('#biped-error').waitFor({ state: 'visible', timeout: 20_000 });
          const text = await visibleText(page, '#biped-error');
          assert.match(text, /internal error/);
          assert.match(text, /simulated panic for the test/);
          assert.equal((await page.evaluate(() => window.biped.failure())).kind, 'panic');
          assert.equal(await page.evaluate(() => window.biped.ready()), false);
          await context.close();
        });

        test('window.biped.csv() after until=1 equals the CLI trace.csv', { timeout: T_TEST }, async () => {
          const link = 'v=1&preset=paper&until=1';
          const { page, context, errors } = await openPage(browser, link);
          await waitReady(page);
          await runToUntil(page);
          const got = await page.evaluate(() => window.biped.csv());
          const want = cliCsv(link, 1);
          const diff = firstDifference(got, want);
          assert.equal(diff, null, diff ?? '');
          assert.deepEqual(errors, []);
          await context.close();
        });
      });
    }

    test('no console errors, failed requests or uncaught exceptions', () => {
      assert.deepEqual(main.errors, []);
    });
  });
}

describe('when the app cannot run', { timeout: 10 * 60_000 }, () => {
  let browser;
  before(async () => {
    browser = await launch('none');
  });
  after(async () => {
    await browser?.close();
  });

  test('no WebGPU and no WebGL2: a readable message, not a blank page', { timeout: T_TEST }, async () => {
    const { page, context } = await openPage(browser);
    await until(page, () => window.biped.failure() !== null, null, 'the page to give up', T_READY);
    const failure = await page.evaluate(() => window.biped.failure());
    assert.equal(failure.kind, 'graphics', JSON.stringify(failure));
    const text = await visibleText(page, '#biped-error');
    assert.match(text, /needs WebGPU or WebGL2/);
    assert.equal(await page.evaluate(() => window.biped.ready()), false);
    fs.writeFileSync(path.join(ARTIFACTS, 'no-webgpu-no-webgl2.png'), await page.screenshot());
    await context.close();
  });

  test('the .wasm cannot be fetched: a readable message', { timeout: T_TEST }, async () => {
    const { page, context } = await openPage(browser, '', {
      route: (c) => c.route('**/*.wasm', (r) => r.fulfill({ status: 404, body: 'gone' })),
    });
    await until(page, () => window.biped.failure() !== null, null, 'the page to give up', T_READY);
    assert.equal((await page.evaluate(() => window.biped.failure())).kind, 'load');
    assert.match(await visibleText(page, '#biped-error'), /could not be loaded/);
    await context.close();
  });

  test('web/main.js cannot be fetched: a readable message', { timeout: T_TEST }, async () => {
    const { page, context } = await openPage(browser, '', {
      route: (c) => c.route('**/web/main.js', (r) => r.fulfill({ status: 404, body: 'gone' })),
    });
    await page.locator('#biped-error').waitFor({ state: 'visible', timeout: T_READY });
    assert.match(await visibleText(page, '#biped-error'), /could not be loaded/);
    await context.close();
  });
});
