// Draws `abtf view`'s page in a real browser — Debian's Chromium, headless, through puppeteer-core —
// once per job, and writes each canvas as a PNG:
//
//   node view-check.js CHROMIUM JOBS.json
//
// JOBS.json: [{ "url": "http://127.0.0.1:PORT/TOKEN/?theta=…&size=WxH", "out": "shot.png" }, …]. The
// page sizes its canvas by ?size=, streams the file's nodes and sets window.abtfView.ready once every
// node is drawn (or window.abtfView.error). Prints one JSON line: the browser's version and, per job,
// what the page reported. `cargo xtask view-check` (xtask/src/view_check.rs) runs it and compares the
// pictures with `abtf render`.
const fs = require('fs');
const puppeteer = require('puppeteer-core');
const [chromium, jobsPath] = process.argv.slice(2);
const jobs = JSON.parse(fs.readFileSync(jobsPath, 'utf8'));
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
    for (const job of jobs) {
      await page.goto(job.url);
      await page.waitForFunction('window.abtfView && (window.abtfView.ready || window.abtfView.error)',
        { timeout: 120000, polling: 100 });
      const r = await page.evaluate(() => ({
        error: window.abtfView.error,
        files: window.abtfView.files,
        png: document.getElementById('gl').toDataURL('image/png'),
      }));
      if (r.error) throw new Error(`${job.url}: ${r.error}`);
      fs.writeFileSync(job.out, Buffer.from(r.png.split(',')[1], 'base64'));
      results.push({ out: job.out, files: r.files });
    }
    console.log(JSON.stringify({ version: await browser.version(), results }));
  } finally {
    await browser.close();
  }
})().catch((e) => { console.error(String(e && e.stack ? e.stack : e)); process.exit(1); });
