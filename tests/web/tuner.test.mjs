// Browser tests of the tuner's ergonomics, on both backends (WebGPU and WebGL2, SwiftShader) at
// 1280×800 and 390×844: labels on every plot axis after an edit, all five plots in the
// viewport, a layout that does not move when a message comes or a value is typed, a typed
// out-of-range value clamped with a message, undo/redo in step with the browser history, the
// narrow layout's drawer, the help overlay and shortcut sheet, device scale 2, "Download CSV"
// byte for byte. They read what the app drew from window.biped.layout() (the app's own
// account of its frame: regions, parameter controls, per plot its frame and the tick labels
// egui_plot drew), not from pixels. Screenshots go to artifacts/.
//
// Run: node --test --test-concurrency=1 tests/web/tuner.test.mjs (after scripts/build-web.sh and
// `cargo build --release --bin biped`). BIPED_BACKENDS=webgl2 (or webgpu) limits the backends.

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import {
  ARTIFACTS,
  appLayout,
  appState,
  cliCsv,
  firstDifference,
  launch,
  openApp,
  sleep,
  startServer,
  waitFor,
  assertLaunchedBackend,
} from './common.mjs';

const T_TEST = 300_000;
const T_READY = 120_000;
const SIZES = [
  { width: 1280, height: 800 },
  { width: 390, height: 844 },
];
const BACKENDS = (process.env.BIPED_BACKENDS || 'webgpu,webgl2')
  .split(',')
  .map((s) => s.trim())
  .filter(Boolean);
/** URL settle time of the app (src/app/url.rs SETTLE) plus a margin. */
const SETTLE_MS = 1600;

let server;
before(async () => {
  server = await startServer();
  fs.mkdirSync(ARTIFACTS, { recursive: true });
});
after(() => server?.stop());

async function ready(page) {
  await waitFor(page, () => window.biped.ready() || window.biped.failure() !== null, null, 'the first frame', T_READY);
  assert.equal(await page.evaluate(() => window.biped.failure()), null);
  await assertLaunchedBackend(page);
}

/** Waits until the walk has run `secs` more seconds. */
async function walkFor(page, secs) {
  const t0 = (await appState(page)).time_s;
  await waitFor(page, (t) => JSON.parse(window.biped.state()).time_s > t, t0 + secs, `${secs} s of walk`);
}

const inside = (r, w, h) => r.x >= -0.5 && r.y >= -0.5 && r.x + r.w <= w + 0.5 && r.y + r.h <= h + 0.5;
const center = (r) => ({ x: r.x + r.w / 2, y: r.y + r.h / 2 });

/** Every plot's axes carry labels, and every plot lies inside the viewport. */
function checkPlots(lay, size, when) {
  assert.equal(lay.plots.length, 5, `${when}: ${lay.plots.length} plots`);
  for (const p of lay.plots) {
    assert.ok(p.y_ticks.length >= 2, `${when}: plot ${p.id} (${p.y_label}) has value labels ${JSON.stringify(p.y_ticks)}`);
    assert.match(p.y_label, /\(.+\)/, `${when}: plot ${p.id}'s axis name has no unit: ${p.y_label}`);
    assert.ok(inside(p.rect, size.width, size.height), `${when}: plot ${p.id} at ${JSON.stringify(p.rect)} is outside ${size.width}×${size.height}`);
    assert.ok(p.frame.h >= 30, `${when}: plot ${p.id} is ${p.frame.h} pt tall`);
  }
  const low = lay.plots[lay.plots.length - 1];
  assert.ok(low.x_ticks.length >= 2, `${when}: time labels ${JSON.stringify(low.x_ticks)}`);
  // The time axes are linked: every plot shows the same time range.
  for (const p of lay.plots) {
    assert.ok(Math.abs(p.x_range[0] - low.x_range[0]) < 1e-6 && Math.abs(p.x_range[1] - low.x_range[1]) < 1e-6,
      `${when}: plot ${p.id} shows ${p.x_range}, the lowest ${low.x_range}`);
  }
}

/** Asserts two geometries are equal, naming what moved. */
function sameGeometry(got, want, what) {
  const moved = [];
  for (const k of new Set([...Object.keys(want.regions), ...Object.keys(got.regions)])) {
    if (JSON.stringify(got.regions[k]) !== JSON.stringify(want.regions[k])) {
      moved.push(`${k}: ${JSON.stringify(want.regions[k])} → ${JSON.stringify(got.regions[k])}`);
    }
  }
  for (let i = 0; i < Math.max(got.plots.length, want.plots.length); i++) {
    if (JSON.stringify(got.plots[i]) !== JSON.stringify(want.plots[i])) {
      moved.push(`plot ${i}: ${JSON.stringify(want.plots[i])} → ${JSON.stringify(got.plots[i])}`);
    }
  }
  assert.deepEqual(moved, [], `${what}:\n${moved.join('\n')}`);
}

/** The regions and plot rectangles, for before/after comparisons ("message" excluded). */
function geometry(lay) {
  const regions = { ...lay.regions };
  delete regions.message;
  delete regions["fall banner"];
  return { regions, plots: lay.plots.map((p) => [p.id, p.rect]) };
}

for (const backend of BACKENDS) {
  describe(`${backend}: tuner ergonomics`, { timeout: 40 * 60_000 }, () => {
    let browser;
    before(async () => {
      browser = await launch(backend);
    });
    after(async () => {
      await browser?.close();
    });

    for (const size of SIZES) {
      const tag = `${backend}-${size.width}x${size.height}`;

      test(`${size.width}×${size.height}: labelled axes after an edit, plots in view, typed value clamped with a notice, layout still, undo/redo`, { timeout: T_TEST }, async () => {
        const { page, context, errors } = await openApp(browser, server.url, 'v=1&preset=paper', { viewport: size });
        await ready(page);
        await walkFor(page, 2);
        let lay = await appLayout(page);
        assert.equal(lay.narrow, size.width < 700, 'narrow layout below 700 pt');
        checkPlots(lay, size, 'at start');

        // An edit through the API, then let the walk run on with it.
        assert.equal(await page.evaluate(() => window.biped.set('kv', '1.5')), '');
        await walkFor(page, 1.5);
        await sleep(SETTLE_MS);
        const f1 = (await appState(page)).preset;
        // A live edit during the run is the run's own value (from t = 0), not a timed event.
        assert.match(f1, /(^|&)kv=1\.5(&|$)/);
        assert.doesNotMatch(f1, /(^|&)e=/);
        lay = await appLayout(page);
        checkPlots(lay, size, 'after an edit');
        fs.writeFileSync(path.join(ARTIFACTS, `tuner-${tag}.png`), await page.screenshot());

        // Narrow: the parameters are in a drawer; open it.
        if (lay.narrow) {
          assert.equal(lay.drawer_open, false);
          await page.evaluate(() => window.biped.params(true));
          await waitFor(page, () => window.biped.layout().drawer_open === true, null, 'the drawer to open');
          lay = await appLayout(page);
          assert.ok(inside(lay.regions.params, size.width, size.height), `drawer ${JSON.stringify(lay.regions.params)}`);
          fs.writeFileSync(path.join(ARTIFACTS, `tuner-${tag}-drawer.png`), await page.screenshot());
        }
        const before = geometry(lay);
        assert.ok(lay.params.kv, `no K_v controls in ${JSON.stringify(Object.keys(lay.params))}`);

        // Type 50 into K_v's field (valid range 0 … 10).
        const field = center(lay.params.kv.value);
        await page.mouse.click(field.x, field.y);
        await sleep(400);
        await page.keyboard.press('Control+A');
        await page.keyboard.type('50');
        await sleep(600);
        const editing = geometry(await appLayout(page));
        sameGeometry(editing, before, 'the layout moved while a value was typed');
        await page.keyboard.press('Enter');
        await waitFor(page, () => /(^|&)kv=10(&|$)/.test(JSON.parse(window.biped.state()).preset), null, 'K_v clamped to 10');
        const s = await appState(page);
        const notice = s.messages.find((m) => m.level === 'warn' && /K_v/.test(m.text) && /50/.test(m.text));
        assert.ok(notice, `no notice of the clamped value: ${JSON.stringify(s.messages)}`);
        assert.match(notice.text, /set to 10/);
        await sleep(300);
        const after1 = geometry(await appLayout(page));
        sameGeometry(after1, before, 'the layout moved when the message came');
        fs.writeFileSync(path.join(ARTIFACTS, `tuner-${tag}-clamped.png`), await page.screenshot());
        checkPlots(await appLayout(page), size, 'after the typed edit');

        // Undo (Ctrl+Z) restores the previous value and the link; redo brings the edit back.
        await sleep(SETTLE_MS);
        const f2 = (await appState(page)).preset;
        assert.equal(await page.evaluate(() => location.hash), `#${f2}`);
        if (lay.narrow) {
          await page.keyboard.press('Escape'); // leave the field, close the drawer
          await waitFor(page, () => window.biped.layout().drawer_open === false, null, 'the drawer to close');
        }
        const scene = center((await appLayout(page)).regions.scene);
        await page.mouse.click(scene.x, scene.y);
        await page.keyboard.press('Control+z');
        await waitFor(page, (f) => JSON.parse(window.biped.state()).preset === f, f1, `the preset before the edit (${f1})`);
        assert.equal(await page.evaluate(() => location.hash), `#${f1}`, 'the address bar follows the undo');
        assert.equal((await appState(page)).can_redo, true);
        await page.keyboard.press('Control+Shift+Z');
        await waitFor(page, (f) => JSON.parse(window.biped.state()).preset === f, f2, `the edit again (${f2})`);
        assert.equal(await page.evaluate(() => location.hash), `#${f2}`);
        assert.equal(await page.evaluate(() => window.biped.panicked()), false);
        assert.deepEqual(errors, []);
        await context.close();
      });
    }

    test('help overlay, shortcut sheet, R while paused', { timeout: T_TEST }, async () => {
      const { page, context, errors } = await openApp(browser, server.url, 'v=1&preset=paper');
      await ready(page);
      await walkFor(page, 1);
      const scene = center((await appLayout(page)).regions.scene);
      await page.mouse.click(scene.x, scene.y);
      await page.keyboard.press('?');
      await waitFor(page, () => window.biped.layout().shortcuts === true, null, 'the shortcut sheet');
      fs.writeFileSync(path.join(ARTIFACTS, `tuner-${backend}-shortcuts.png`), await page.screenshot());
      await page.keyboard.press('Escape');
      await waitFor(page, () => window.biped.layout().shortcuts === false, null, 'the sheet to close');
      await page.keyboard.press('h');
      await waitFor(page, () => window.biped.layout().help === true, null, 'the help overlay');
      fs.writeFileSync(path.join(ARTIFACTS, `tuner-${backend}-help.png`), await page.screenshot());
      await page.keyboard.press('Escape');
      // R while paused restarts and stays paused.
      await page.keyboard.press('Space');
      await waitFor(page, () => JSON.parse(window.biped.state()).playing === false, null, 'pause');
      await page.keyboard.press('r');
      await waitFor(page, () => JSON.parse(window.biped.state()).time_s === 0, null, 'the restart');
      await sleep(800);
      const s = await appState(page);
      assert.equal(s.playing, false, 'R while paused must not start the walk');
      assert.equal(s.time_s, 0);
      assert.deepEqual(errors, []);
      await context.close();
    });

    test('device scale 2: the interface at its size in points, the scene in view', { timeout: T_TEST }, async () => {
      const { page, context, errors } = await openApp(browser, server.url, 'v=1&preset=paper', { scale: 2 });
      await ready(page);
      await walkFor(page, 1);
      await waitFor(page, () => window.biped.layout().screen.w > 1200, null, 'the canvas at device resolution');
      const lay = await appLayout(page);
      assert.ok(Math.abs(lay.screen.w - 1280) < 1 && Math.abs(lay.screen.h - 800) < 1, `screen ${JSON.stringify(lay.screen)} points`);
      assert.equal(lay.pixels_per_point, 2);
      assert.ok(lay.regions.scene.h > 200, `scene ${JSON.stringify(lay.regions.scene)}`);
      checkPlots(lay, { width: 1280, height: 800 }, 'device scale 2');
      fs.writeFileSync(path.join(ARTIFACTS, `tuner-${backend}-1280x800-dpr2.png`), await page.screenshot());
      assert.deepEqual(errors, []);
      await context.close();
    });

    if (backend === (BACKENDS.includes('webgl2') ? 'webgl2' : BACKENDS[0])) {
      test('"Download CSV" equals the CLI trace.csv byte for byte; a bad link stays in the address bar', { timeout: T_TEST }, async () => {
        const link = 'v=1&preset=paper&until=1';
        const { page, context, errors } = await openApp(browser, server.url, link);
        await ready(page);
        await page.evaluate(() => window.biped.speed(5));
        await waitFor(page, () => JSON.parse(window.biped.state()).at_until === true, null, 'the stop time');
        const [download] = await Promise.all([
          page.waitForEvent('download', { timeout: 60_000 }),
          page.evaluate(() => window.biped.downloadCsv()),
        ]);
        const file = path.join(ARTIFACTS, 'download.csv');
        await download.saveAs(file);
        const got = fs.readFileSync(file, 'utf8');
        const diff = firstDifference(got, cliCsv(link, 1));
        assert.equal(diff, null, diff ?? '');
        const s = await appState(page);
        assert.ok(s.messages.some((m) => /^saved /.test(m.text)), JSON.stringify(s.messages));

        const bad = 'v=1&preset=paper&kv=abc&zz=1';
        await page.evaluate((l) => {
          location.hash = l;
        }, bad);
        await waitFor(page, () => JSON.parse(window.biped.state()).notices.length > 0, null, 'the notices');
        await sleep(SETTLE_MS);
        assert.equal(await page.evaluate(() => location.hash), `#${bad}`, 'the pasted link stays as given');
        assert.deepEqual(errors, []);
        await context.close();
      });
    }
  });
}
