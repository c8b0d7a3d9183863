// Renders an `abtf fit` .glb's plane in a real browser — Chromium, headless, through puppeteer-core —
// with three.js (fit-check.html) under one directional light, and writes the canvas as a PNG:
//
//   node fit-check.js CHROMIUM THREE_DIR PAGE_DIR GLB WIDTH THETA PHI OUT.png [plane|sphere]
//
// `cargo xtask gltf` (xtask/src/gltf.rs) runs it and compares the picture with `abtf render --fit`.
// The page is served from 127.0.0.1 on a free port for the run (ES modules do not load from file://).
const http = require('http');
const fs = require('fs');
const path = require('path');
const puppeteer = require('puppeteer-core');
const [chromium, threeDir, pageDir, glb, width, theta, phi, out, shape = 'plane'] = process.argv.slice(2);
const types = { '.html': 'text/html', '.js': 'text/javascript', '.glb': 'model/gltf-binary' };
const server = http.createServer((req, res) => {
  const url = new URL(req.url, 'http://x');
  let file;
  if (url.pathname === '/material.glb') file = glb;
  else if (url.pathname.startsWith('/three/')) {
    // Only files inside three's package: a path that climbs out of it is refused.
    const root = path.resolve(threeDir);
    file = path.resolve(root, '.' + path.sep + decodeURIComponent(url.pathname.slice('/three/'.length)));
    if (!file.startsWith(root + path.sep)) file = null;
  }
  else if (url.pathname === '/' || url.pathname === '/index.html') file = path.join(pageDir, 'fit-check.html');
  else file = null;
  if (!file) { res.writeHead(404); res.end(); return; }
  fs.readFile(file, (err, data) => {
    if (err) { res.writeHead(404); res.end(); return; }
    res.writeHead(200, { 'Content-Type': types[path.extname(file)] || 'application/octet-stream' });
    res.end(data);
  });
});
server.listen(0, '127.0.0.1', async () => {
  const port = server.address().port;
  const browser = await puppeteer.launch({
    executablePath: chromium,
    headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
  try {
    const page = await browser.newPage();
    page.on('console', (m) => console.error('page:', m.text()));
    await page.goto(`http://127.0.0.1:${port}/index.html?theta=${theta}&phi=${phi}&width=${width}&shape=${shape}`);
    await page.waitForFunction('window.result !== undefined', { timeout: 60000 });
    const r = await page.evaluate('window.result');
    if (r.error) throw new Error(r.error);
    fs.writeFileSync(out, Buffer.from(r.png.split(',')[1], 'base64'));
    console.log(JSON.stringify({ width: r.width, height: r.height, version: await browser.version() }));
  } finally {
    await browser.close();
    server.close();
  }
});
