// @ts-check
// Browser tests of the auto-tune in the page, on both backends: a small search (one free gain, a
// two-cell map, walks of 2 s) runs in the Web Workers beside the walk and finishes; its best
// score never falls from one generation to the next; its evaluations are the CLI's, byte for byte
// (`biped tune --preset <its tune link> --out DIR` writes the same evaluations.jsonl); Adopt opens
// the best's link as one undoable step; Stop and Resume give the same search; a bad search text
// is one notice and the run is untouched. Screenshots go to artifacts/.
//
// Run: node --test --test-concurrency=1 tests/web/tune.test.mjs (after scripts/build-web.sh and
// `cargo build --release --bin biped`).

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { ARTIFACTS, BIPED_BIN, appState, assertBackend, launch, need, openApp, startServer, waitFor } from './common.mjs';

const T_TEST = 400_000;
const T_READY = 120_000;
const BACKENDS = ['webgpu', 'webgl2'];
/** Four candidates in generations of two, on a two-cell map of 2-s walks, from a K_v too low to
 * walk both cells (score 0.5): the search finds 0.75 (`biped tune` with this spec). */
const START = 'v=1&preset=paper&kv=0.35';
const SPEC = 'free=kv:0.3:2,h1:0.06:0.2;duration=2;budget=4;popsize=2;seed=3;objective=map=vdes=0.5,0.9';
/** A longer search for Stop and Resume: three candidates a generation on three cells of 3-s walks. */
const SPEC_STOP = 'free=kv:0.3:2,h1:0.06:0.2;duration=3;budget=6;popsize=3;seed=5;objective=map=vdes=0.5,0.7,0.9';
/** The fragment of a link (what link() and best_link share). @param {string} l */
const frag = (l) => l.slice(l.indexOf('#') + 1);

let server;
before(async () => {
  server = await startServer();
  fs.mkdirSync(ARTIFACTS, { recursive: true });
});
after(() => server?.stop());

/** @param {import('playwright-core').Page} page */
const tuneState = async (page) => JSON.parse(await page.evaluate(() => window.biped.tune_state()));

/** `biped tune --preset LINK --out DIR`: the evaluations.jsonl it writes. */
function cliEvaluations(link) {
  need(BIPED_BIN, 'build it with `cargo build --release --bin biped`');
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'biped-tune-'));
  try {
    execFileSync(BIPED_BIN, ['tune', '--preset', link, '--out', dir, '--jobs', '1'], { encoding: 'utf8' });
    return fs.readFileSync(path.join(dir, 'evaluations.jsonl'), 'utf8');
  } finally {
    fs.rmSync(dir, { recursive: true, force: true });
  }
}

/** @param {import('playwright-core').Page} page @param {string} backend */
async function ready(page, backend) {
  await waitFor(page, () => window.biped.ready() || window.biped.failure() !== null, null, 'the first frame', T_READY);
  assert.equal(await page.evaluate(() => window.biped.failure()), null);
  await assertBackend(page, backend);
}

for (const backend of BACKENDS) {
  describe(`${backend}: auto-tune in the page`, { timeout: 30 * 60_000 }, () => {
    /** @type {import('playwright-core').Browser} */
    let browser;
    before(async () => {
      browser = await launch(backend);
    });
    after(async () => {
      await browser?.close();
    });

    test('a search finishes in the workers, its best never falls, its evaluations are the CLI\'s, Adopt opens the best', { timeout: T_TEST }, async () => {
      const { page, context, errors } = await openApp(browser, server.url, START);
      try {
        await ready(page, backend);
        assert.equal(await page.evaluate((s) => window.biped.tune(s), SPEC), '');
        let t = await tuneState(page);
        assert.equal(t.open, true, 'the window opens with the search');
        assert.equal(t.running, true);
        assert.equal(t.budget, 4);
        // The walk goes on while the search runs (the workers do the walking).
        const t0 = (await appState(page)).time_s;
        await waitFor(page, () => JSON.parse(window.biped.tune_state()).done, null, 'the search to finish', 300_000);
        assert.ok((await appState(page)).time_s > t0, 'the walk kept going during the search');
        t = await tuneState(page);
        assert.deepEqual(t.notices, []);
        assert.equal(t.evaluations, 4);
        assert.ok(t.history.length >= 2, `generations: ${t.history.length}`);
        for (let i = 1; i < t.history.length; i++) {
          assert.ok(t.history[i].best_score >= t.history[i - 1].best_score, `best so far never falls: ${JSON.stringify(t.history)}`);
        }
        assert.ok(t.best_score !== null && t.start_score !== null && t.best_score > t.start_score, `the search improves on its start: ${t.start_score} → ${t.best_score}`);
        assert.ok(t.tune_link && /(^|&)tune=/.test(t.tune_link), `the search's link: ${t.tune_link}`);
        assert.ok(t.rect, 'the convergence chart is drawn');
        await page.screenshot({ path: path.join(ARTIFACTS, `tune-${backend}.png`) });
        // The same search from the CLI: the same evaluations, byte for byte.
        const page_jsonl = await page.evaluate(() => window.biped.tune_evaluations());
        const cli_jsonl = cliEvaluations(t.tune_link);
        assert.equal(page_jsonl, cli_jsonl, 'the page\'s evaluations are biped tune\'s');
        // Adopt the best: the run shown is its link; Undo brings the start back.
        const before_link = await page.evaluate(() => window.biped.link());
        assert.equal(await page.evaluate(() => window.biped.tune_adopt()), '');
        const adopted = await page.evaluate(() => window.biped.link());
        assert.ok(t.best_link, 'a best link');
        assert.equal(frag(adopted), frag(t.best_link), 'link() is the best\'s');
        assert.notEqual(frag(adopted), frag(before_link));
        assert.equal(await page.evaluate(() => window.biped.undo()), true, 'Adopt is one undo step');
        await waitFor(page, (l) => window.biped.link() === l, before_link, 'the start back after Undo');
        assert.match(await page.evaluate(() => window.biped.tune_adopt(999)), /./, 'adopting an evaluation that is not there is refused');
        assert.deepEqual(errors, []);
      } finally {
        await context.close();
      }
    });

    test('Stop, then Resume: the same search as without the stop; a bad search text is one notice', { timeout: T_TEST }, async () => {
      const { page, context, errors } = await openApp(browser, server.url, START);
      try {
        await ready(page, backend);
        const link = await page.evaluate(() => window.biped.link());
        assert.match(await page.evaluate(() => window.biped.tune('free=nosuchkey;budget=4;objective=rough')), /nosuchkey/);
        assert.equal(await page.evaluate(() => window.biped.link()), link, 'a refused search leaves the run as it was');
        // Stop as soon as the first walk of the search is in (polled in the page: a generation of
        // this search takes a fraction of a second in the workers).
        const how = await page.evaluate((spec) => new Promise((resolve) => {
          const why = window.biped.tune(spec);
          if (why) resolve(why);
          const iv = setInterval(() => {
            const t = JSON.parse(window.biped.tune_state());
            if (t.walks_done > 0 || t.done) {
              window.biped.tune_stop();
              clearInterval(iv);
              resolve(t.done ? 'done before a stop' : 'stopped');
            }
          }, 1);
        }), SPEC_STOP);
        assert.equal(how, 'stopped');
        let t = await tuneState(page);
        assert.equal(t.running, false);
        assert.equal(t.paused, true);
        const elapsed = t.elapsed_s;
        await new Promise((r) => setTimeout(r, 500));
        assert.equal((await tuneState(page)).elapsed_s, elapsed, 'the clock stops with the search');
        await page.evaluate(() => window.biped.tune_resume());
        await waitFor(page, () => JSON.parse(window.biped.tune_state()).done, null, 'the resumed search to finish', 300_000);
        t = await tuneState(page);
        const jsonl = await page.evaluate(() => window.biped.tune_evaluations());
        assert.equal(jsonl, cliEvaluations(/** @type {string} */ (t.tune_link)), 'stop and resume change nothing');
        assert.deepEqual(errors, []);
      } finally {
        await context.close();
      }
    });
  });
}
