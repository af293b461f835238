// @ts-check
// Browser tests of the tuning loop (change a gain, see what it does, keep it), on both backends:
// an edit is the run's value (kept from t = 0 on Reset, `key=value` in the link); a 20-frame
// slider drag is one history entry and no event; an edit at t = 0 neither pins a run A nor sets
// a stop time; A and B are compared over the same window; the layout does not follow a pinned
// table, an open map or a long preset name; the fall and stop banners stay visible above the
// windows; the run library survives a reload; a 100-kB link's notice fits the panel; the
// renderer says which backend it is and why. Screenshots go to artifacts/.
//
// Run: node --test --test-concurrency=1 tests/web/loop.test.mjs (after scripts/build-web.sh and
// `cargo build --release --bin biped`).

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import {
  ARTIFACTS,
  appLayout,
  appState,
  assertBackend,
  cliRun,
  colourStats,
  decodePng,
  launch,
  openApp,
  sleep,
  startServer,
  waitFor,
} from './common.mjs';

const T_TEST = 300_000;
const T_READY = 120_000;
const BACKENDS = ['webgpu', 'webgl2'];
/** URL settle time of the app (src/app/session/link_history.rs SETTLE) plus a margin. */
const SETTLE_MS = 1600;

let server;
before(async () => {
  server = await startServer();
  fs.mkdirSync(ARTIFACTS, { recursive: true });
});
after(() => server?.stop());

/** @param {import('playwright-core').Page} page @param {string} backend */
async function ready(page, backend) {
  await waitFor(page, () => window.biped.ready() || window.biped.failure() !== null, null, 'the first frame', T_READY);
  assert.equal(await page.evaluate(() => window.biped.failure()), null);
  await assertBackend(page, backend);
}

/**
 * Opens the app at HASH and runs BODY with it; the page's context is closed whatever happens (a
 * context left open by a failed test would starve the next one of SwiftShader's GPU process).
 * @param {import('playwright-core').Browser} browser
 * @param {string} hash
 * @param {(app: {page: import('playwright-core').Page, context: import('playwright-core').BrowserContext, errors: string[]}) => Promise<void>} body
 */
async function withApp(browser, hash, body) {
  const app = await openApp(browser, server.url, hash);
  try {
    await body(app);
  } finally {
    await app.context.close();
  }
}

/** @param {import('playwright-core').Page} page @param {number} t */
const untilTime = (page, t) => waitFor(page, (x) => JSON.parse(window.biped.state()).time_s >= x, t, `t ≥ ${t} s`);

/** @param {{x: number, y: number, w: number, h: number}} r */
const center = (r) => ({ x: r.x + r.w / 2, y: r.y + r.h / 2 });

/** @param {{x: number, y: number, w: number, h: number}} a @param {{x: number, y: number, w: number, h: number}} b */
const overlaps = (a, b) => a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;

/** The window's regions that must not move, as JSON (the message, banners and windows excluded). */
function fixedRegions(lay) {
  const keep = ['toolbar', 'timeline', 'status', 'params', 'scene', 'phase', 'plots', 'return map', 'legend'];
  return JSON.stringify(Object.fromEntries(keep.filter((k) => lay.regions[k]).map((k) => [k, lay.regions[k]])));
}

for (const backend of BACKENDS) {
  describe(`${backend}: the tuning loop`, { timeout: 40 * 60_000 }, () => {
    /** @type {import('playwright-core').Browser} */
    let browser;
    before(async () => {
      browser = await launch(backend);
    });
    after(async () => {
      await browser?.close();
    });

    test('an edit is the run\'s value: applied now, kept from t = 0 on Reset, key=value in the link; at t = 0 no pin, no stop', { timeout: T_TEST }, async () => {
      await withApp(browser, 'v=1&preset=paper', async ({ page, errors }) => {
      await ready(page, backend);
      await untilTime(page, 1.5);
      assert.equal(await page.evaluate(() => window.biped.set('kv', '2.48')), '');
      let s = await appState(page);
      assert.match(s.preset, /(^|&)kv=2\.48(&|$)/, s.preset);
      assert.doesNotMatch(s.preset, /(^|&)e=/, 'no timed event');
      assert.deepEqual(s.events, []);
      assert.equal(s.live_edited, true, 'the walk shows a live edit');
      // Reset: the walk from t = 0 with the value, which is the link's walk.
      await page.evaluate(() => window.biped.reset());
      await waitFor(page, () => JSON.parse(window.biped.state()).live_edited === false, null, 'the reset');
      await page.evaluate(() => window.biped.play(false));
      await page.evaluate(() => window.biped.seek(0));
      s = await appState(page);
      assert.match(s.preset, /(^|&)kv=2\.48(&|$)/, 'Reset keeps the value');
      // Home, then an edit at t = 0: no comparison, no stop time.
      await page.evaluate(() => window.biped.play(true));
      await untilTime(page, 1.0);
      await page.evaluate(() => window.biped.command('home'));
      assert.equal(await page.evaluate(() => window.biped.set('kv', '1.5')), '');
      s = await appState(page);
      assert.equal(s.pinned, null, 'an edit at t = 0 does not pin A');
      assert.doesNotMatch(s.preset, /(^|&)until=/, 'nor set a stop time');
      assert.match(s.preset, /(^|&)kv=1\.5(&|$)/);
      await page.evaluate(() => window.biped.play(true));
      await untilTime(page, 2.0);
      assert.equal((await appState(page)).at_until, false, 'the walk goes on past where it was');
      // The link replays what the tuner now walks: the CLI's hash at the same time.
      await page.evaluate(() => window.biped.play(false));
      s = await appState(page);
      const cli = cliRun(s.preset, ['--duration', String(s.time_s)]);
      assert.equal(s.trace_hash, cli.trace_hash, `the link ${s.preset} replays the walk`);
      assert.deepEqual(errors, []);
      });
    });

    test('a 20-frame slider drag is one history entry and no event; with recording on, one event', { timeout: T_TEST }, async () => {
      await withApp(browser, 'v=1&preset=paper', async ({ page, errors }) => {
      await ready(page, backend);
      await untilTime(page, 1.0);
      await sleep(SETTLE_MS);
      const drag = async () => {
        const lay = await appLayout(page);
        const r = lay.params.kv.slider;
        const y = r.y + r.h / 2;
        const before = await page.evaluate(() => history.length);
        const top = lay.params.kv.slider.y;
        await page.mouse.move(r.x + r.w * 0.3, y);
        await page.mouse.down();
        for (let i = 1; i <= 20; i++) {
          await page.mouse.move(r.x + r.w * (0.3 + 0.015 * i), y);
          await page.evaluate(() => new Promise((res) => requestAnimationFrame(() => res(undefined))));
          const now = (await appLayout(page)).params.kv.slider.y;
          assert.ok(Math.abs(now - top) < 0.5, `the slider moved ${now - top} pt down the panel mid-drag`);
        }
        await page.mouse.up();
        await sleep(SETTLE_MS);
        return (await page.evaluate(() => history.length)) - before;
      };
      const entries = await drag();
      let s = await appState(page);
      assert.equal(entries, 1, `one drag, ${entries} history entries`);
      assert.deepEqual(s.events, [], 'no event');
      assert.match(s.preset, /(^|&)kv=/);
      await page.evaluate(() => window.biped.record_events(true));
      await drag();
      s = await appState(page);
      assert.equal(s.events.length, 1, `recording: one event per drag, got ${JSON.stringify(s.events)}`);
      assert.equal(s.playing, true, 'the walk plays on after the drag');
      assert.deepEqual(errors, []);
      });
    });

    test('A and B over the same window; fork and pin state cleared on open, preset change and Unpin', { timeout: T_TEST }, async () => {
      await withApp(browser, 'v=1&preset=flat', async ({ page, errors }) => {
      await ready(page, backend);
      await page.evaluate(() => window.biped.speed(4));
      await untilTime(page, 2.0);
      assert.equal(await page.evaluate(() => window.biped.pin()), '');
      const a = (await appState(page)).pinned;
      assert.ok(a, 'A is pinned');
      const aUntil = Number(/until=([0-9.]+)/.exec(a)[1]);
      assert.equal(await page.evaluate(() => window.biped.set('kv', '1.1')), '');
      await page.evaluate(() => window.biped.reset());
      await waitFor(page, () => JSON.parse(window.biped.state()).at_until === true, null, 'B at its stop time');
      const table = JSON.parse(await page.evaluate(() => window.biped.compare()));
      assert.ok(Math.abs(table.window_s - aUntil) < 1e-9, `window ${table.window_s} = A's ${aUntil}`);
      const s = await appState(page);
      assert.ok(Math.abs(s.time_s - aUntil) < 1e-9, `B ran as long as A (${s.time_s})`);
      const bCli = cliRun(s.preset.split('&a=')[0], ['--duration', String(table.window_s)]);
      assert.equal(table.b_trace_hash, bCli.trace_hash, 'B over the window is the CLI run of B to that time');
      // Unpin clears the comparison; a preset change and an open clear a fork.
      await page.evaluate(() => window.biped.unpin());
      assert.equal((await appState(page)).pinned, null);
      await page.evaluate(() => window.biped.seek(1.0));
      await page.evaluate(() => window.biped.record_events(true));
      assert.equal(await page.evaluate(() => window.biped.set('kv', '0.9')), '');
      assert.ok((await appState(page)).forked_at_s !== null, 'an event at a past time forks');
      await page.evaluate(() => window.biped.open('v=1&preset=paper'));
      const o = await appState(page);
      assert.equal(o.forked_at_s, null, 'open clears the fork');
      assert.equal(o.pinned, null);
      assert.deepEqual(errors, []);
      });
    });

    test('the layout stays put with a pinned table, an open map and a long preset name; banners stay above windows', { timeout: T_TEST }, async () => {
      await withApp(browser, 'v=1&preset=paper', async ({ page, errors }) => {
      await ready(page, backend);
      await untilTime(page, 1.0);
      const base = await appLayout(page);
      const want = fixedRegions(base);
      assert.equal(base.regions.toolbar.h < 40, true, `one toolbar row at 1280: ${JSON.stringify(base.regions.toolbar)}`);
      assert.equal(await page.evaluate(() => window.biped.pin()), '');
      await sleep(600);
      assert.equal(fixedRegions(await appLayout(page)), want, 'a pinned table moved the layout');
      await page.evaluate(() => window.biped.map({ axes: [{ key: 'amp', lo: 0, hi: 0.02, n: 2 }], duration: 1 }));
      await waitFor(page, () => Boolean(window.biped.layout().regions['map window']), null, 'the map window');
      assert.equal(fixedRegions(await appLayout(page)), want, 'the open map moved the layout');
      await page.evaluate(() => window.biped.open('v=1&preset=paper-position-control'));
      await sleep(600);
      const long = await appLayout(page);
      assert.equal(long.regions.toolbar.h, base.regions.toolbar.h, 'a long preset name wrapped the toolbar');
      // A walk that falls, with the map open over the scene: the banner is drawn above it.
      await page.evaluate(() => window.biped.open('v=1&preset=flat&e=0.5:push=-200,0,0.1&map=amp=0,0.01;duration=1'));
      await waitFor(page, () => JSON.parse(window.biped.state()).fell === true, null, 'the fall');
      await waitFor(page, () => Boolean(window.biped.layout().regions['fall banner']), null, 'the fall banner');
      // An area is laid out in the frame it appears and painted from the next: wait for two
      // frames that agree on where it is.
      let lay = await appLayout(page);
      for (;;) {
        await page.evaluate(() => new Promise((res) => requestAnimationFrame(() => requestAnimationFrame(() => res(undefined)))));
        const next = await appLayout(page);
        if (JSON.stringify(next.regions['fall banner']) === JSON.stringify(lay.regions['fall banner'])) break;
        lay = next;
      }
      const banner = lay.regions['fall banner'];
      const scene = lay.regions.scene;
      assert.ok(banner.x >= scene.x - 0.5 && banner.x + banner.w <= scene.x + scene.w + 0.5, `banner ${JSON.stringify(banner)} within the scene ${JSON.stringify(scene)}`);
      const shot = await page.screenshot();
      fs.writeFileSync(path.join(ARTIFACTS, `loop-${backend}-banner.png`), shot);
      const img = await decodePng(shot);
      const c = center(banner);
      const stats = colourStats(img, { x: c.x - 20, y: c.y - 4, width: 40, height: 8 });
      assert.ok(stats.distinct >= 2, 'the banner shows text at its centre');
      if (lay.regions['map window'] && overlaps(lay.regions['map window'], banner)) {
        // Where they overlap, the banner's fill is what shows.
        const i = (Math.round(banner.y + 3) * img.width + Math.round(c.x)) * 4;
        assert.ok(img.data[i] > 200 && img.data[i + 1] < 240, `banner fill at its top: rgb(${img.data[i]}, ${img.data[i + 1]}, ${img.data[i + 2]})`);
      }
      assert.deepEqual(errors, []);
      });
    });

    test('the run library survives a reload; a 100-kB link\'s notice fits with Dismiss in view', { timeout: T_TEST }, async () => {
      await withApp(browser, 'v=1&preset=flat', async ({ page, errors }) => {
      await ready(page, backend);
      await page.evaluate(() => window.biped.speed(4));
      await untilTime(page, 1.0);
      assert.equal(await page.evaluate(() => window.biped.library_add('flat 1 s')), '');
      await page.evaluate(() => window.biped.open('v=1&preset=paper'));
      await untilTime(page, 1.0);
      assert.equal(await page.evaluate(() => window.biped.library_add('paper 1 s')), '');
      await page.reload({ waitUntil: 'load' });
      await ready(page, backend);
      let lib = JSON.parse(await page.evaluate(() => window.biped.library()));
      assert.deepEqual(lib.runs.map((r) => r.name), ['flat 1 s', 'paper 1 s'], 'the library after a reload');
      assert.equal(await page.evaluate(() => window.biped.library_show(0, true)), '');
      assert.equal(await page.evaluate(() => window.biped.library_show(1, true)), '');
      await waitFor(page, () => JSON.parse(window.biped.library()).runs.every((r) => r.done === true), null, 'the shown runs simulated');
      lib = JSON.parse(await page.evaluate(() => window.biped.library()));
      assert.deepEqual(lib.columns, ['this run', 'flat 1 s', 'paper 1 s']);
      assert.ok(lib.window_s > 0 && lib.window_s <= 1.0 + 1e-9, `window ${lib.window_s}`);
      assert.ok(lib.rows.every((r) => r.values.length === 3), 'one column per run');
      // A 100-kB link: its notice is cut to its start and its size; Dismiss stays in view.
      const junk = 'x'.repeat(100_000);
      await page.evaluate((l) => window.biped.open(l), `v=1&preset=paper&kv=${junk}`);
      await waitFor(page, () => Boolean(window.biped.layout().regions.notices), null, 'the notices');
      const lay = await appLayout(page);
      const box = lay.regions.notices;
      assert.ok(box.h < 320, `the notices take ${box.h} pt`);
      assert.ok(box.y + box.h <= lay.regions.params.y + lay.regions.params.h + 0.5, 'inside the panel');
      const s = await appState(page);
      assert.ok(s.notices.length > 0);
      fs.writeFileSync(path.join(ARTIFACTS, `loop-${backend}-notice.png`), await page.screenshot());
      assert.deepEqual(errors, []);
      });
    });

    test('the renderer is the one asked for and says why; on its own the app picks WebGL2 on a software WebGPU adapter', { timeout: T_TEST }, async () => {
      // As asked (openApp adds ?renderer=): the state names it and why.
      const asked = await openApp(browser, server.url, 'v=1&preset=paper');
      try {
        await ready(asked.page, backend);
        assert.match((await appState(asked.page)).backend_reason, /as asked/);
      } finally {
        await asked.context.close();
      }
      // Unasked: SwiftShader's WebGPU adapter is a software one, so the page picks WebGL2 (this
      // browser's flags are WebGPU's, so only the choice is checked, not a WebGL2 frame).
      const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
      try {
        const page = await context.newPage();
        await page.goto(`${server.url}#v=1&preset=paper`, { waitUntil: 'load' });
        await waitFor(page, () => window.biped.renderer_choice() !== null, null, 'the renderer choice', T_READY);
        const choice = await page.evaluate(() => window.biped.renderer_choice());
        assert.equal(choice.webgpu, false, `without ?renderer= on SwiftShader: ${JSON.stringify(choice)}`);
        if (backend === 'webgpu') assert.match(choice.reason, /software WebGPU adapter/, choice.reason);
        else assert.match(choice.reason, /no WebGPU adapter/, choice.reason);
      } finally {
        await context.close();
      }
    });
  });
}
