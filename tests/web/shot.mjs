// Screenshots of the tuner for reviews and the README: node tests/web/shot.mjs OUT_DIR [HASH] [WxH ...]
// (after scripts/build-web.sh). WebGL2 on SwiftShader; waits for 2 s of walk.
import fs from 'node:fs';
import path from 'node:path';
import { appUrl, launch, startServer, waitFor } from './common.mjs';

const out = process.argv[2] || 'artifacts';
const hash = process.argv[3] || 'v=1&preset=paper';
const sizes = (process.argv.slice(4).length ? process.argv.slice(4) : ['1280x800']).map((s) => s.split('x').map(Number));
fs.mkdirSync(out, { recursive: true });
const server = await startServer();
const browser = await launch('webgl2');
try {
  for (const [width, height] of sizes) {
    const context = await browser.newContext({ viewport: { width, height } });
    const page = await context.newPage();
    await page.goto(appUrl(browser, server.url, hash), { waitUntil: 'load' });
    await waitFor(page, () => window.biped.ready(), null, 'ready', 120000);
    await waitFor(page, () => JSON.parse(window.biped.state()).time_s > 2 || JSON.parse(window.biped.state()).at_until, null, '2 s', 120000);
    const file = path.join(out, `tuner-${width}x${height}.png`);
    fs.writeFileSync(file, await page.screenshot());
    fs.writeFileSync(file.replace('.png', '.json'), JSON.stringify(await page.evaluate(() => window.biped.layout()), null, 1));
    console.log(file);
    await context.close();
  }
} finally {
  await browser.close();
  server.stop();
}
