// @ts-check
// Checks what the desktop tuner left in artifacts/desktop/ after 5 s under Xvfb
// (scripts/desktop-smoke.sh runs it, then this): it printed nothing on stderr, it walked, drew
// with a GPU backend, laid out the same regions and plots as the browser build reports from
// window.biped.layout(), and its own screenshot shows the light theme's window (X11 says no theme:
// the fallback) with the walker on it.
//
// Run: scripts/desktop-smoke.sh (builds and starts the tuner, then runs this file).

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import { ARTIFACTS, colourStats, decodePng } from './common.mjs';

const DIR = path.join(ARTIFACTS, 'desktop');
/** LIGHT.background of src/app/ui/theme.rs: the window's and the scene's fill. */
const LIGHT_BACKGROUND = [240, 244, 249];

const read = (name) => {
  const file = path.join(DIR, name);
  assert.ok(fs.existsSync(file), `${file} is missing: run scripts/desktop-smoke.sh`);
  return fs.readFileSync(file);
};

/** @param {{x: number, y: number, w: number, h: number}} r @param {{w: number, h: number}} s */
const inside = (r, s) => r.x >= -0.5 && r.y >= -0.5 && r.x + r.w <= s.w + 0.5 && r.y + r.h <= s.h + 0.5;

test('a normal start prints nothing on stderr (no XDG_RUNTIME_DIR warnings under X11)', () => {
  const err = read('stderr.txt').toString('utf8');
  assert.equal(err.trim(), '', `stderr:\n${err}`);
});

test('it walked for the 5 s and drew with a GPU backend, in the light theme', () => {
  /** @type {import('../../web/biped').State} */
  const s = JSON.parse(read('state.json').toString('utf8'));
  assert.equal(s.ready, true);
  assert.notEqual(s.backend, 'none', `backend ${s.backend} (${s.backend_reason})`);
  assert.ok(s.time_s >= 1.0, `only ${s.time_s} s walked`);
  assert.equal(s.fell, false, `it fell: ${s.fall_reason}`);
  assert.ok(s.frames >= 10, `${s.frames} frames`);
  assert.equal(s.system_theme, null, 'X11 has no theme setting');
  assert.equal(s.theme_choice, 'system');
  assert.equal(s.theme, 'light', 'the fallback theme');
});

test('the layout() report: the regions and plots the browser tests check, inside the window', () => {
  /** @type {import('../../web/biped').LayoutInfo} */
  const lay = JSON.parse(read('layout.json').toString('utf8'));
  assert.equal(lay.narrow, false);
  for (const key of ['toolbar', 'params', 'scene', 'phase', 'plots', 'timeline', 'status']) {
    const r = lay.regions[key];
    assert.ok(r, `no ${key} region: ${Object.keys(lay.regions).join(', ')}`);
    assert.ok(r.w > 10 && r.h > 10, `${key} is ${r.w}×${r.h}`);
    assert.ok(inside(r, lay.screen), `${key} at ${JSON.stringify(r)} is outside ${lay.screen.w}×${lay.screen.h}`);
  }
  assert.equal(lay.plots.length, 5, `${lay.plots.length} plots`);
  for (const p of lay.plots) {
    assert.ok(p.y_ticks.length >= 2, `plot ${p.id} (${p.y_label}) has value labels ${JSON.stringify(p.y_ticks)}`);
    assert.match(p.y_label, /\(.+\)/, `plot ${p.id}'s axis name has no unit`);
    assert.ok(inside(p.rect, lay.screen), `plot ${p.id} is outside the window`);
  }
  assert.ok(lay.plots[4].x_ticks.length >= 2, 'time labels');
  // The open sections' sliders (the speed law's four at the start).
  assert.ok(Object.keys(lay.params).length >= 4, `${Object.keys(lay.params).length} parameter controls`);
});

test('its screenshot: the whole window, the light theme\'s fill, a walker on it', async () => {
  const img = await decodePng(read('desktop.png'));
  const lay = JSON.parse(read('layout.json').toString('utf8'));
  assert.equal(img.width, Math.round(lay.screen.w * lay.pixels_per_point));
  assert.equal(img.height, Math.round(lay.screen.h * lay.pixels_per_point));
  const all = colourStats(img);
  assert.ok(all.distinct > 200, `only ${all.distinct} colours: a blank window?`);
  const k = lay.pixels_per_point;
  const s = lay.regions.scene;
  const scene = { x: s.x * k, y: s.y * k, width: s.w * k, height: s.h * k };
  const st = colourStats(img, scene);
  assert.ok(st.distinct >= 8, `the scene has ${st.distinct} colours`);
  // The sky's colour is the background's (the clear colour under the scene): most of a grid of
  // points over the scene's upper half, where only the legend, the walker and ticks cover it.
  let sky = 0;
  const seen = [];
  for (let gy = 1; gy <= 5; gy++) {
    for (let gx = 1; gx <= 5; gx++) {
      const x = Math.floor(scene.x + (scene.width * gx) / 6);
      const y = Math.floor(scene.y + (scene.height * gy) / 12);
      const i = (y * img.width + x) * 4;
      const c = [img.data[i], img.data[i + 1], img.data[i + 2]];
      seen.push(`rgb(${c})`);
      if (c.every((v, j) => Math.abs(v - LIGHT_BACKGROUND[j]) <= 3)) sky++;
    }
  }
  assert.ok(sky >= 10, `${sky} of 25 points are the light background: ${seen.join(' ')}`);
});
