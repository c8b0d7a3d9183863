// Draws `abtf view`'s page in a real browser — Debian's Chromium, headless, through puppeteer-core —
// once per job, and writes each canvas (or, for a `page` job, the whole page) as a PNG:
//
//   node view-check.js CHROMIUM JOBS.json
//
// Jobs on the same files (the same URL but for the view in its query) after the first are drawn by
// the loaded page's window.abtfView.apply, as a user changing the controls would, not by a reload.
// JOBS.json: [{ "url": "http://127.0.0.1:PORT/TOKEN/?theta=…&size=WxH", "out": "shot.png", "page": false,
// "live": false }, …]; a `live` job's url is `abtf simulate --view`'s live page, whose preview link
// is followed once the scan is complete.
// The page sizes its canvas by ?size=, streams the files' data and sets window.abtfView.ready once
// everything is drawn (or window.abtfView.error). After the first job the light is dragged on the
// page's disc (straight up from the centre, half way out: θ 45°, φ 90°) and the readout must follow.
// Prints one JSON line: the browser's version and, per job, what the page reported (each file's upload
// path, the difference view's figures; for the first, the dragged light and its picture). `cargo xtask view-check` (xtask/src/view_check.rs) runs it and
// compares the pictures with `abtf render` and the figures with `abtf diff`.
const fs = require('fs');
const puppeteer = require('puppeteer-core');
const [chromium, jobsPath] = process.argv.slice(2);
const jobs = JSON.parse(fs.readFileSync(jobsPath, 'utf8'));
// Drags on the light disc from its centre to half its radius straight up; the page's light and its
// θ/φ readout must say θ 45°, φ 90° (up on screen is +v, 90° counter-clockwise from +u). The canvas
// after the drag is written to `out` and the light it was drawn under returned, for the CPU reference.
async function drag(page, out) {
  const b = await (await page.$('#disc')).boundingBox();
  const r = b.width / 2 - 6, cx = b.x + b.width / 2, cy = b.y + b.height / 2;
  await page.mouse.move(cx + 1, cy);
  await page.mouse.down();
  await page.mouse.move(cx, cy - r / 2, { steps: 4 });
  await page.mouse.up();
  await page.waitForFunction(() => document.getElementById('readout').textContent.includes('45.0°'),
    { timeout: 10000, polling: 100 }).catch(() => {});
  const v = await page.evaluate(() => ({ ...window.abtfView.view, readout: document.getElementById('readout').textContent }));
  if (Math.abs(v.theta - 45) > 0.5 || Math.abs(v.phi - 90) > 0.5 || !v.readout.includes('θ 45.0°') || !v.readout.includes('φ 90.0°')) {
    throw new Error(`dragging the light on the disc to θ 45°, φ 90° gave ${JSON.stringify(v)}`);
  }
  // The redraw the drag asked for, then the canvas.
  await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))));
  const png = await page.evaluate(() => document.getElementById('gl').toDataURL('image/png'));
  fs.writeFileSync(out, Buffer.from(png.split(',')[1], 'base64'));
  return { theta: v.theta, phi: v.phi, out };
}

(async () => {
  const browser = await puppeteer.launch({
    executablePath: chromium,
    headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
  const results = [];
  try {
    const page = await browser.newPage();
    await page.setViewport({ width: 1200, height: 800, deviceScaleFactor: 1 });
    page.on('console', (m) => console.error('page:', m.text()));
    page.on('pageerror', (e) => console.error('page error:', e.message));
    let loaded = null;
    for (const job of jobs) {
      let live = null;
      if (job.live) {
        // `abtf simulate --view`'s live page: wait for the scan to complete (the server stays up),
        // its contact sheet to load and the preview's link; photograph it; then open the preview.
        await page.goto(job.url);
        await page.waitForFunction(() => document.querySelector('#preview a') &&
          document.getElementById('state').textContent.startsWith('complete') &&
          document.getElementById('sheet').complete && document.getElementById('sheet').naturalWidth > 0,
        { timeout: 300000, polling: 250 });
        live = await page.evaluate(() => ({
          state: document.getElementById('state').textContent,
          rotations: document.getElementById('rotations').textContent,
          sheet: [document.getElementById('sheet').naturalWidth, document.getElementById('sheet').naturalHeight],
          preview: document.querySelector('#preview a').href,
        }));
        await page.screenshot({ path: job.out.replace(/\.png$/, '-live-page.png') });
        job.url = live.preview;
      }
      // Another view of the files the page has loaded: set by abtfView.apply, not by loading the
      // page (and compiling its shaders) again; anything that changes what is loaded reloads.
      const u = new URL(job.url);
      const loadKey = `${u.origin}${u.pathname}?upload=${u.searchParams.get('upload')}&budget=${u.searchParams.get('budget_mib')}`;
      if (!job.page && !job.live && loadKey === loaded) {
        await page.evaluate((search) => window.abtfView.apply(search), u.search);
      } else {
        await page.goto(job.url);
        await page.waitForFunction('window.abtfView && (window.abtfView.ready || window.abtfView.error)',
          { timeout: 120000, polling: 100 });
        loaded = job.page || job.live ? null : loadKey;
      }
      const r = await page.evaluate(() => ({
        error: window.abtfView.error,
        files: window.abtfView.files,
        difference: window.abtfView.difference,
        png: document.getElementById('gl').toDataURL('image/png'),
      }));
      if (r.error) throw new Error(`${job.url}: ${r.error}`);
      if (job.page) {
        await page.screenshot({ path: job.out });
      } else {
        fs.writeFileSync(job.out, Buffer.from(r.png.split(',')[1], 'base64'));
      }
      results.push({ out: job.out, files: r.files, difference: r.difference, live });
      if (results.length === 1 && !job.page && !job.live) {
        results[0].dragged = await drag(page, job.out.replace(/\.png$/, '-dragged.png'));
      }
    }
    console.log(JSON.stringify({ version: await browser.version(), results }));
  } finally {
    await browser.close();
  }
})().catch((e) => { console.error(String(e && e.stack ? e.stack : e)); process.exit(1); });
