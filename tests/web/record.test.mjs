// @ts-check
// Browser test of Record, on both backends: record(true) starts a WebM recording of the canvas,
// the toolbar's command and state() say so, record(false) saves the file (a download) and
// resolves to its size; the file is non-empty and starts with WebM's EBML header
// (1A 45 DF A3) and names the webm doc type.
//
// Run: node --test --test-concurrency=1 tests/web/record.test.mjs (after scripts/build-web.sh).

import assert from 'node:assert/strict';
import fs from 'node:fs';
import { after, before, describe, test } from 'node:test';
import { appState, assertBackend, launch, openApp, sleep, startServer, waitFor } from './common.mjs';

const BACKENDS = ['webgpu', 'webgl2'];

let server;
before(async () => {
  server = await startServer();
});
after(() => server?.stop());

for (const backend of BACKENDS) {
  describe(`${backend}: Record`, { timeout: 10 * 60_000 }, () => {
    /** @type {import('playwright-core').Browser} */
    let browser;
    before(async () => {
      browser = await launch(backend);
    });
    after(async () => {
      await browser?.close();
    });

    test('record(true), two seconds, record(false): a WebM file of the walk is saved and its size returned', { timeout: 240_000 }, async () => {
      const { page, context, errors } = await openApp(browser, server.url, 'v=1&preset=paper');
      try {
        await waitFor(page, () => window.biped.ready() || window.biped.failure() !== null, null, 'the first frame', 120_000);
        assert.equal(await page.evaluate(() => window.biped.failure()), null);
        await assertBackend(page, backend);
        assert.equal(await page.evaluate(() => window.biped.record(true)), 0);
        let s = await appState(page);
        assert.equal(s.video_recording, true);
        const cmds = JSON.parse(await page.evaluate(() => window.biped.commands()));
        const rec = cmds.find((/** @type {any} */ c) => c.name === 'toggle_record');
        assert.ok(rec, 'Record is a command');
        assert.equal(rec.label, 'Stop rec.', 'the toolbar shows the recording');
        await sleep(2500);
        s = await appState(page);
        assert.ok((s.video_bytes ?? 0) > 0, `bytes recorded so far: ${s.video_bytes}`);
        const download = page.waitForEvent('download', { timeout: 30_000 });
        const size = await page.evaluate(() => window.biped.record(false));
        const d = await download;
        assert.match(d.suggestedFilename(), /^biped-paper-t\d+s\.webm$/);
        const file = await d.path();
        const bytes = fs.readFileSync(file);
        assert.ok(size > 1000, `the file's size: ${size}`);
        assert.equal(bytes.length, size, 'record(false) resolves to the saved file\'s size');
        assert.deepEqual([...bytes.subarray(0, 4)], [0x1a, 0x45, 0xdf, 0xa3], 'EBML magic');
        assert.ok(bytes.subarray(0, 64).includes(Buffer.from('webm')), 'doc type webm');
        s = await appState(page);
        assert.equal(s.video_recording, false);
        assert.equal(s.video_bytes, null);
        assert.equal(s.video_saved_bytes, size);
        assert.equal(await page.evaluate(() => window.biped.record(false)), 0, 'stopping again saves nothing');
        assert.deepEqual(errors, []);
      } finally {
        await context.close();
      }
    });
  });
}
