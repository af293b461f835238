// @ts-check
// Browser tests of the themes (docs/themes.md), on both backends: with the page's
// `prefers-color-scheme` dark the tuner is drawn in the dark theme whole, light in the light one
// whole — every region of the window (toolbar, parameters, scene, plots, timeline, status line,
// the help overlay) has a fill of the theme in use, never a light panel beside dark widgets — at
// 1280×800 and 390×844; the theme's choice (window.biped.theme, the cycle_theme command the
// toolbar's button runs) wins over the system's, survives a reload and follows a change of the
// system's preference while it is 'system'. Screenshots of each theme and size go to artifacts/.
//
// Run: node --test --test-concurrency=1 tests/web/theme.test.mjs (after scripts/build-web.sh).

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { ARTIFACTS, appLayout, appState, assertLaunchedBackend, decodePng, launch, openApp, startServer, waitFor } from './common.mjs';

const T_TEST = 300_000;
const T_READY = 120_000;
const BACKENDS = (process.env.BIPED_BACKENDS || 'webgpu,webgl2')
  .split(',')
  .map((s) => s.trim())
  .filter(Boolean);
const SIZES = [
  { width: 1280, height: 800 },
  { width: 390, height: 844 },
];
/** The regions whose fill is the theme's (those the layout has at that size). */
const REGIONS = ['toolbar', 'params', 'scene', 'phase', 'plots', 'timeline', 'status'];
/**
 * WCAG relative luminance below which a fill is dark and above which it is light. The themes'
 * fills are far from both (dark: 0.01–0.03, light: 0.85–1.0); egui's own defaults of the other
 * theme, which a half-applied theme shows, are on the other side.
 */
const DARK_MAX = 0.1;
const LIGHT_MIN = 0.6;

let server;
before(async () => {
  server = await startServer();
  fs.mkdirSync(ARTIFACTS, { recursive: true });
});
after(() => server?.stop());

/** @param {import('playwright-core').Page} page */
async function ready(page) {
  await waitFor(page, () => window.biped.ready() || window.biped.failure() !== null, null, 'the first frame', T_READY);
  assert.equal(await page.evaluate(() => window.biped.failure()), null);
  await assertLaunchedBackend(page);
}

/** WCAG 2's relative luminance of an sRGB colour. @param {number[]} rgb */
function luminance([r, g, b]) {
  const lin = (u) => {
    const c = u / 255;
    return c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4;
  };
  return 0.2126 * lin(r) + 0.7152 * lin(g) + 0.0722 * lin(b);
}

/** The most common colour of RECT (CSS px) in the decoded screenshot IMG, and its share. */
function dominant(img, rect) {
  const x0 = Math.max(0, Math.floor(rect.x));
  const y0 = Math.max(0, Math.floor(rect.y));
  const x1 = Math.min(img.width, Math.floor(rect.x + rect.w));
  const y1 = Math.min(img.height, Math.floor(rect.y + rect.h));
  const counts = new Map();
  for (let y = y0; y < y1; y++) {
    for (let x = x0; x < x1; x++) {
      const i = (y * img.width + x) * 4;
      const k = (img.data[i] << 16) | (img.data[i + 1] << 8) | img.data[i + 2];
      counts.set(k, (counts.get(k) ?? 0) + 1);
    }
  }
  let best = 0;
  let n = 0;
  for (const [k, c] of counts) {
    if (c > n) {
      best = k;
      n = c;
    }
  }
  return { rgb: [best >> 16, (best >> 8) & 255, best & 255], share: n / Math.max(1, (x1 - x0) * (y1 - y0)) };
}

/**
 * Asserts that every region the last frame drew has a fill of THEME ('light' or 'dark') in a
 * screenshot, which is kept as artifacts/NAME.png; returns the fills found.
 * @param {import('playwright-core').Page} page @param {string} theme @param {string} name
 */
async function assertDrawnIn(page, theme, name) {
  const s = await appState(page);
  assert.equal(s.theme, theme, `the app says it draws in ${s.theme}`);
  // Two frames after the change, so the screenshot and the layout are of the new theme.
  const frames = s.frames;
  await waitFor(page, (f) => JSON.parse(window.biped.state()).frames >= f + 2, frames, 'two more frames');
  const png = await page.screenshot();
  fs.writeFileSync(path.join(ARTIFACTS, `${name}.png`), png);
  const img = await decodePng(png);
  const lay = await appLayout(page);
  const scale = img.width / lay.screen.w;
  const found = {};
  const wrong = [];
  for (const key of REGIONS) {
    const r = lay.regions[key];
    if (!r || r.w < 4 || r.h < 4) continue;
    const d = dominant(img, { x: r.x * scale, y: r.y * scale, w: r.w * scale, h: r.h * scale });
    const l = luminance(d.rgb);
    found[key] = `rgb(${d.rgb.join(',')}) ${(100 * d.share).toFixed(0)}% L=${l.toFixed(3)}`;
    if (theme === 'dark' ? l > DARK_MAX : l < LIGHT_MIN) wrong.push(`${key}: ${found[key]}`);
  }
  assert.ok(Object.keys(found).length >= 4, `only ${Object.keys(found).join(', ')} drawn`);
  assert.deepEqual(wrong, [], `${name}: regions not in the ${theme} theme (a mixed look):\n${wrong.join('\n')}`);
  return found;
}

for (const backend of BACKENDS) {
  describe(`${backend}: themes`, { timeout: 40 * 60_000 }, () => {
    /** @type {import('playwright-core').Browser} */
    let browser;
    before(async () => {
      browser = await launch(backend);
    });
    after(async () => {
      await browser?.close();
    });

    for (const size of SIZES) {
      for (const scheme of /** @type {const} */ (['dark', 'light'])) {
        test(`${size.width}×${size.height}, prefers-color-scheme: ${scheme}: the whole window in the ${scheme} theme, help overlay included`, { timeout: T_TEST }, async () => {
          const app = await openApp(browser, server.url, 'v=1&preset=paper', { viewport: size, colorScheme: scheme });
          try {
            const { page, errors } = app;
            await ready(page);
            const s = await appState(page);
            assert.equal(s.system_theme, scheme, 'the app sees the page\'s prefers-color-scheme');
            assert.equal(s.theme_choice, 'system');
            const tag = `theme-${scheme}-${backend}-${size.width}x${size.height}`;
            await assertDrawnIn(page, scheme, tag);
            await page.evaluate(() => window.biped.help(true));
            await waitFor(page, () => window.biped.layout().help === true, null, 'the help overlay');
            await assertDrawnIn(page, scheme, `${tag}-help`);
            assert.deepEqual(errors, []);
          } finally {
            await app.context.close();
          }
        });
      }
    }

    test('the chosen theme wins over the system\'s, is kept across a reload, and "system" follows the system live', { timeout: T_TEST }, async () => {
      const app = await openApp(browser, server.url, 'v=1&preset=paper', { colorScheme: 'dark' });
      try {
        const { page, errors } = app;
        await ready(page);
        const theme = (name) => page.evaluate((n) => window.biped.theme(n), name);
        const until = (field, value) =>
          waitFor(page, ([f, v]) => JSON.parse(window.biped.state())[f] === v, [field, value], `state().${field} = ${value}`);
        assert.equal((await appState(page)).theme, 'dark');
        assert.match(await theme('sepia'), /'sepia' is not light, dark or system/);
        assert.equal((await appState(page)).theme_choice, 'system', 'a refused name changes nothing');
        assert.equal(await theme('light'), '');
        await until('theme', 'light');
        await assertDrawnIn(page, 'light', `theme-chosen-light-${backend}`);
        // The toolbar's button: system → light → dark → system.
        assert.equal(await page.evaluate(() => window.biped.command('cycle_theme')), true);
        await until('theme_choice', 'dark');
        await until('theme', 'dark');
        const cmd = JSON.parse(await page.evaluate(() => window.biped.commands())).find((c) => c.name === 'cycle_theme');
        assert.ok(cmd, 'cycle_theme is among the commands');
        assert.match(cmd.label, /Theme: dark/);
        // Light under a dark system, across a reload (this browser's storage).
        assert.equal(await theme('light'), '');
        await until('theme', 'light');
        await page.reload({ waitUntil: 'load' });
        await ready(page);
        let s = await appState(page);
        assert.equal(s.theme_choice, 'light', 'the choice survives the reload');
        assert.equal(s.theme, 'light');
        assert.equal(s.system_theme, 'dark');
        await assertDrawnIn(page, 'light', `theme-reloaded-light-${backend}`);
        // Back to the system's, which then changes.
        assert.equal(await theme('system'), '');
        await until('theme', 'dark');
        await page.emulateMedia({ colorScheme: 'light' });
        await until('system_theme', 'light');
        await until('theme', 'light');
        await assertDrawnIn(page, 'light', `theme-system-changed-${backend}`);
        s = await appState(page);
        assert.equal(s.theme_choice, 'system');
        assert.deepEqual(errors, []);
      } finally {
        await app.context.close();
      }
    });
  });
}
