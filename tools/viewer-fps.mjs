// Frame rate of a `cargo xtask view` page in Chromium: loads PAGE#bench=SECONDS (the page
// redraws a new frame at every display refresh for that long) and prints the frame rate, the
// page's own time per frame (pose update + render call) and the WebGL renderer.
//
//   mkdir -p /tmp/viewer-fps && (cd /tmp/viewer-fps && npm i playwright-core@1)
//   NODE_PATH=/tmp/viewer-fps/node_modules node tools/viewer-fps.mjs target/view/case-study.html 4
//
// playwright-core drives Debian's Chromium (MODEX_CHROMIUM or /usr/bin/chromium); it is not a
// dependency of modex. Without a GPU, Chromium renders with SwiftShader (software WebGL).
import { createRequire } from 'node:module';
import path from 'node:path';

const require = createRequire(path.join(process.env.NODE_PATH || process.cwd(), 'x.js'));
const { chromium } = require('playwright-core');
const page = path.resolve(process.argv[2] || 'target/view/case-study.html');
const seconds = process.argv[3] || '4';
const browser = await chromium.launch({
  executablePath: process.env.MODEX_CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run'],
});
const tab = await browser.newPage({ viewport: { width: 1280, height: 800 } });
const errors = [];
tab.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
await tab.goto(`file://${page}#bench=${seconds}`);
await tab.waitForFunction(() => document.getElementById('state').dataset.benchFps, null, { timeout: 300000 });
const d = await tab.evaluate(() => ({ ...document.getElementById('state').dataset }));
console.log(JSON.stringify({
  page, fps: Number(d.benchFps).toFixed(1), page_ms_per_frame: Number(d.benchMs).toFixed(2),
  frames: Number(d.benchFrames), renderer: d.renderer, console_errors: errors,
}));
await browser.close();
process.exit(errors.length ? 1 : 0);
