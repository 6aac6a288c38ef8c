// Opens a `strahl compare --report` page in headless Chromium and writes down
// what a test needs to judge it (tests/report.rs makes the judgements):
// console errors, every request, window.strahlReport's answers, the effect
// of zoom, pan, flip and exposure, the hover readout, screenshots.
//
//   node tests/report/drive.mjs CONFIG.json
//
// CONFIG: { report, out, screenshot, zoomShot?, pixels: [[x, y], ...], loads?,
//           nodeDir, chromium, pidFile, viewport: {width, height} }
// It starts one browser, records its pid in pidFile at once (the leader of
// the process group its processes share, so that the caller can stop them
// should this script die) and closes it however it ends. (Chromium's crash
// handlers leave the group; the caller finds them by the XDG_CONFIG_HOME it
// gives, which names their database.)
import { createRequire } from 'node:module';
import { readFileSync, writeFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';

const config = JSON.parse(readFileSync(process.argv[2], 'utf8'));
const { chromium } = createRequire(join(config.nodeDir, 'package.json'))('playwright-core');
const TIME_LIMIT_MS = 120_000;

// The browser this script started: its child process running Chromium
// (Playwright starts it in a process group of its own).
function browserPid() {
  for (const entry of readdirSync('/proc')) {
    if (!/^\d+$/.test(entry)) continue;
    try {
      const stat = readFileSync(`/proc/${entry}/stat`, 'utf8');
      const fields = stat.slice(stat.lastIndexOf(')') + 2).split(' ');
      if (Number(fields[1]) === process.pid && stat.includes('(chromium')) return Number(entry);
    } catch {
      // the process ended while we looked
    }
  }
  return null;
}

async function drive(browser, result) {
  const context = await browser.newContext({ viewport: config.viewport, deviceScaleFactor: 1 });
  const reportUrl = pathToFileURL(config.report).href;
  const page = await context.newPage();
  result.consoleErrors = [];
  result.consoleWarnings = [];
  result.requests = [];
  page.on('console', (m) => {
    if (m.type() === 'error') result.consoleErrors.push(m.text());
    if (m.type() === 'warning') result.consoleWarnings.push(m.text());
  });
  page.on('pageerror', (e) => result.consoleErrors.push(`uncaught: ${e.message}`));
  context.on('request', (r) => result.requests.push(r.url()));
  page.on('websocket', (ws) => result.requests.push(ws.url()));
  // Nothing but the report itself may load; anything else is recorded above and refused.
  await context.route('**/*', (route) =>
    route.request().url() === reportUrl ? route.continue() : route.abort('blockedbyclient'),
  );

  // Loaded `loads` times: each load's time to ready (ms since navigation), so
  // that a caller can tell the page's time from a busy machine's pauses.
  result.readyMs = [];
  for (let k = 0; k < (config.loads ?? 1); k++) {
    await page.goto(reportUrl, { waitUntil: 'load', timeout: 60_000 });
    result.readyMs.push(
      await page.evaluate(async () => {
        await window.strahlReport.ready;
        return window.strahlReport.readyMs;
      }),
    );
  }
  result.timings = await page.evaluate(() => window.strahlReport.timings);
  result.metrics = await page.evaluate(() => window.strahlReport.metrics);
  result.values = await page.evaluate(
    (points) => points.map(([x, y]) => window.strahlReport.valueAt(x, y)),
    config.pixels,
  );
  result.valueAtOutside = await page.evaluate(() => {
    try {
      window.strahlReport.valueAt(window.strahlReport.metrics.width, 0);
      return 'no error';
    } catch (e) {
      return e.name;
    }
  });
  result.table = await page.$$eval('[data-key]', (cells) =>
    cells.map((c) => ({ key: c.dataset.key, value: c.dataset.value, text: c.textContent })),
  );
  result.scaleFitText = await page.$eval('.sentence.scale-fit', (p) => p.textContent);
  result.flipCaption = await page.$eval('#view-flip figcaption', (f) => f.textContent);
  await page.screenshot({ path: config.screenshot });

  // Canvas state: each view's transform, and a digest of its pixels.
  const canvases = () =>
    page.evaluate(() =>
      ['test', 'reference', 'diff', 'flip'].map((name) => {
        const canvas = document.querySelector(`#view-${name} canvas`);
        const data = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
        let sum = 0;
        let hash = 0x811c9dc5; // FNV-1a over every byte
        for (let i = 0; i < data.length; i++) {
          if (i % 4 !== 3) sum += data[i];
          hash = Math.imul(hash ^ data[i], 16777619) >>> 0;
        }
        return { transform: canvas.style.transform, rendering: getComputedStyle(canvas).imageRendering, sum, hash };
      }),
    );
  const zoom = () => page.evaluate(() => window.strahlReport.zoom);
  result.initial = { zoom: await zoom(), canvases: await canvases() };

  // The scripting hook.
  await page.evaluate(() => window.strahlReport.setZoom(8));
  result.afterSetZoom = { zoom: await zoom(), canvases: await canvases() };
  if (config.zoomShot) await page.locator('#view-test .viewport').screenshot({ path: config.zoomShot });

  // The hover readout at the middle of the test view.
  const box = await page.locator('#view-test .viewport').boundingBox();
  const [cx, cy] = [box.x + box.width / 2, box.y + box.height / 2];
  await page.mouse.move(cx, cy);
  result.readout = await page.evaluate(() => ({
    pixel: document.getElementById('readout-pixel').textContent,
    rows: Array.from(document.querySelectorAll('#readout tbody tr')).map((tr) =>
      Array.from(tr.querySelectorAll('td')).map((td) => td.textContent),
    ),
  }));

  // The wheel (zoom out around the pointer) and a drag, on the diff view.
  const diffBox = await page.locator('#view-diff .viewport').boundingBox();
  await page.mouse.move(diffBox.x + diffBox.width / 2, diffBox.y + diffBox.height / 2);
  await page.mouse.wheel(0, 400);
  await page.waitForFunction((z) => window.strahlReport.zoom < z, 8);
  result.afterWheel = { zoom: await zoom(), canvases: await canvases() };
  await page.mouse.down();
  await page.mouse.move(diffBox.x + diffBox.width / 2 + 40, diffBox.y + diffBox.height / 2 + 25, { steps: 4 });
  await page.mouse.up();
  result.afterDrag = { zoom: await zoom(), canvases: await canvases() };

  // Keys: F flips the test view to the reference, ] raises the exposure, S switches to linear.
  await page.keyboard.press('f');
  result.afterFlip = {
    caption: await page.$eval('#view-test .name', (n) => n.textContent),
    canvases: await canvases(),
  };
  await page.keyboard.press('f');
  result.afterFlipBack = { canvases: await canvases() };
  await page.keyboard.press(']');
  await page.keyboard.press(']');
  result.afterExposure = {
    state: await page.$eval('#view-reference .display-state', (n) => n.textContent),
    canvases: await canvases(),
  };
  await page.keyboard.press('s');
  result.afterLinear = {
    state: await page.$eval('#view-reference .display-state', (n) => n.textContent),
    canvases: await canvases(),
  };
  await context.close();
}

async function main() {
  const result = { browserPid: null };
  const browser = await chromium.launch({
    executablePath: config.chromium,
    headless: true,
    chromiumSandbox: false,
    args: [
      '--disable-gpu',
      '--disable-quic',
      '--no-first-run',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
    ],
    timeout: 60_000,
  });
  const timer = setTimeout(() => {
    console.error(`drive.mjs: no result within ${TIME_LIMIT_MS} ms`);
    browser.close().finally(() => process.exit(3));
  }, TIME_LIMIT_MS);
  try {
    result.browserPid = browserPid();
    writeFileSync(config.pidFile, String(result.browserPid ?? ''));
    await drive(browser, result);
  } catch (e) {
    result.error = String(e && e.stack ? e.stack : e);
  } finally {
    await browser.close();
    clearTimeout(timer);
  }
  writeFileSync(config.out, JSON.stringify(result, null, 1));
  process.exitCode = result.error ? 1 : 0;
}

main().catch((e) => {
  console.error(e);
  process.exit(2);
});
