// Node.js smoke test of the WASM core: the core-only module the site's Web Workers load runs the
// same walks as the native build, to the bit (same trace hash, same trace.csv bytes).
//
// Two loadings of the same cargo output are checked:
//   - the `--target nodejs` glue (<target dir>/wasm/web-node, written by scripts/build-web.sh),
//   - the site's own `--target web` glue and wasm-opt'ed module (dist/pkg/biped_worker*),
//     through initSync, so a wasm-opt that breaks the module fails here, before any browser
//     starts.
// The app's own module (dist/pkg/biped*) is instantiated too: the browser tests run its walks.
// Run: node --test tests/web/node-smoke.test.mjs (after scripts/build-web.sh and
// `cargo build --release --bin biped`).

import assert from 'node:assert/strict';
import fs from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { before, describe, test } from 'node:test';
import { DIST, NODE_PKG, cliCsv, cliRun, firstDifference, need } from './common.mjs';

/** Links whose walks must match the native build (`until` is the duration). */
const LINKS = [
  'v=1&preset=paper&until=3',
  'v=1&preset=flat&until=3',
  'v=1&preset=rough-steps&seed=7&until=3',
  'v=1&preset=paper&kv=1.2&terrain=slope&slope=0.03&until=2',
  'v=1&preset=slow&until=2',
  'v=1&preset=vertical-risers&until=2',
  'v=1&preset=robust&until=3',
  'v=1&preset=robust&terrain=steps&steph=0.04&stepw=0.05&incline=-0.05&until=3',
];
/** Links with timed events (parameter changes and pushes, several at one time). */
const EVENT_LINKS = [
  'v=1&preset=paper&until=3&e=1:push=20,0,0.1&e=1.5:kv=1.1',
  'v=1&preset=rough-steps&seed=7&until=3&e=0.5:push=-8,4,0.05&e=0.5:push=3,0,0.2&e=2:swing=task&e=2.25:tordes=0.05',
  'v=1&preset=flat&until=3&e=1.2:push=-150,0,0.1',
];
const CSV_LINK = 'v=1&preset=paper&until=1';
const CSV_EVENT_LINK = 'v=1&preset=paper&until=1.5&e=0.5:push=15,-3,0.1&e=1:vdes=0.9';
/** A comparison link: run B (flat with a push) against run A (its `a=`). */
const COMPARE_LINK = 'v=1&preset=flat&until=2&e=1:push=20,0,0.1&a=v%3D1%26preset%3Dflat%26until%3D2';

const modules = {};

before(async () => {
  const nodeGlue = need(path.join(NODE_PKG, 'biped_worker.js'), 'run scripts/build-web.sh');
  modules.nodejs = createRequire(import.meta.url)(nodeGlue);

  const webGlue = need(path.join(DIST, 'pkg', 'biped_worker.js'), 'run scripts/build-web.sh');
  const wasm = need(path.join(DIST, 'pkg', 'biped_worker_bg.wasm'), 'run scripts/build-web.sh');
  const web = await import(pathToFileURL(webGlue).href);
  web.initSync({ module: fs.readFileSync(wasm) });
  modules.site = web;
});

test("the app's module instantiates (wasm-opt kept it valid) and exports the page's handle", async () => {
  const glue = need(path.join(DIST, 'pkg', 'biped.js'), 'run scripts/build-web.sh');
  const wasm = need(path.join(DIST, 'pkg', 'biped_bg.wasm'), 'run scripts/build-web.sh');
  const app = await import(pathToFileURL(glue).href);
  app.initSync({ module: fs.readFileSync(wasm) });
  assert.equal(typeof app.WebHandle, 'function');
});

const native = new Map();
function nativeRun(link) {
  if (!native.has(link)) native.set(link, cliRun(link));
  return native.get(link);
}

for (const which of ['nodejs', 'site']) {
  describe(`WASM core (${which === 'nodejs' ? '--target nodejs glue' : 'dist/pkg, wasm-opt'})`, () => {
    test('core_version answers', () => {
      const v = modules[which].core_version();
      assert.match(v, /^\d+\.\d+\.\d+/);
    });

    for (const link of LINKS) {
      test(`core_run('${link}') matches biped run`, () => {
        const got = JSON.parse(modules[which].core_run(link, 0));
        assert.equal(got.error, undefined, `core_run reported an error: ${got.error}`);
        const want = nativeRun(link);
        assert.match(got.trace_hash, /^[0-9a-f]{16}$/);
        assert.equal(got.trace_hash, want.trace_hash, `trace_hash differs for ${link}`);
        // Every field both summaries have is the same (floats to the bit).
        for (const k of Object.keys(got)) {
          if (k in want && k !== 'link') {
            assert.deepEqual(got[k], want[k], `summary field ${k} differs for ${link}`);
          }
        }
      });
    }

    for (const link of EVENT_LINKS) {
      test(`core_run('${link}') with events matches biped run`, () => {
        const got = JSON.parse(modules[which].core_run(link, 0));
        assert.equal(got.error, undefined, `core_run reported an error: ${got.error}`);
        const want = nativeRun(link);
        assert.equal(got.trace_hash, want.trace_hash, `trace_hash differs for ${link}`);
        for (const k of Object.keys(got)) {
          if (k in want && k !== 'link') assert.deepEqual(got[k], want[k], `summary field ${k} differs for ${link}`);
        }
      });
    }

    test(`core_csv('${CSV_EVENT_LINK}') with events equals biped run's trace.csv byte for byte`, () => {
      const got = modules[which].core_csv(CSV_EVENT_LINK, 0);
      const want = cliCsv(CSV_EVENT_LINK, 1.5);
      assert.match(got.split("\n")[0], /(^|,)fx_ext,fy_ext(,|$)/);
      const diff = firstDifference(got, want);
      assert.equal(diff, null, diff ?? '');
    });

    test('a comparison link gives the same runs and A/B table as biped run', () => {
      const got = JSON.parse(modules[which].core_run(COMPARE_LINK, 0));
      assert.equal(got.error, undefined, `core_run reported an error: ${got.error}`);
      const want = nativeRun(COMPARE_LINK);
      assert.equal(got.a.trace_hash, want.a.trace_hash);
      assert.equal(got.b.trace_hash, want.b.trace_hash);
      assert.notEqual(got.a.trace_hash, got.b.trace_hash);
      assert.deepEqual(got.compare, want.compare);
    });

    test('bad events are refused with one line each', () => {
      const got = JSON.parse(modules[which].core_run('v=1&preset=paper&until=2&e=1:zz=1&e=5:kv=1&e=1:push=1', 0));
      assert.equal(typeof got.error, 'string');
      assert.equal(got.error.split('\n').length, 3, got.error);
      assert.match(got.error, /zz/);
      assert.match(got.error, /stop time/);
      assert.match(got.error, /push needs/);
    });

    test('an explicit duration overrides the link (core_run(link, 1.5))', () => {
      const got = JSON.parse(modules[which].core_run('v=1&preset=flat', 1.5));
      const want = cliRun('v=1&preset=flat', ['--duration', '1.5']);
      assert.equal(got.trace_hash, want.trace_hash);
    });

    test(`core_csv('${CSV_LINK}', 1) equals biped run's trace.csv byte for byte`, () => {
      const got = modules[which].core_csv(CSV_LINK, 1);
      const want = cliCsv(CSV_LINK, 1);
      assert.ok(want.split('\n').length > 100, 'the CLI trace has rows');
      const diff = firstDifference(got, want);
      assert.equal(diff, null, diff ?? '');
    });

    test('a bad link is refused with the keys named', () => {
      const got = JSON.parse(modules[which].core_run('v=1&kv=abc&zz=1', 1));
      assert.equal(typeof got.error, 'string');
      assert.match(got.error, /kv/);
      assert.match(got.error, /zz/);
    });
  });
}
