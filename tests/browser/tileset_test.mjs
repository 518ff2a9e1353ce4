// A tileset of any size in a real browser (issue 16): serves TILESET_DIR and the viewer's
// build/viewer/crust-tileset-check.js over http on 127.0.0.1, opens a page in headless Debian
// Chromium that loads the tileset with three.js and 3d-tiles-renderer tile by tile
// (src/viewer/tileset_check.js), and checks that every tile loads and decodes, that the
// triangles add up to what tileset.json says, and that no console error occurred.
//
//   node tests/browser/tileset_test.mjs TILESET_DIR [--json RESULT.json]
//
// Exit 0: passed, 1: failed, 77: skipped (no Chromium).
import { createReadStream, existsSync, statSync, writeFileSync } from 'node:fs';
import { createServer } from 'node:http';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const CHROMIUM = '/usr/bin/chromium';
const CHROMIUM_ARGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
];

function fail(message) {
  console.error(`FAILED: ${message}`);
  process.exit(1);
}

const args = process.argv.slice(2);
const jsonAt = args.indexOf('--json');
const resultJson = jsonAt >= 0 ? args.splice(jsonAt, 2)[1] : null;
if (args.length !== 1) {
  console.error('usage: node tileset_test.mjs TILESET_DIR [--json RESULT.json]');
  process.exit(2);
}
const dir = path.resolve(args[0]);
if (!existsSync(path.join(dir, 'tileset.json'))) fail(`${dir}: no tileset.json`);
if (!existsSync(CHROMIUM)) {
  console.log(`SKIPPED: chromium not found at ${CHROMIUM} (apt-get install chromium)`);
  process.exit(77);
}
const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const viewer = path.resolve(process.env.CRUST_VIEWER_DIR ?? path.join(repo, 'build', 'viewer'));
const bundle = path.join(viewer, 'crust-tileset-check.js');
if (!existsSync(bundle)) fail(`${bundle} does not exist: build the viewer target`);
const require = createRequire(path.join(viewer, 'node_modules', 'crust-tileset-test.js'));
const { chromium } = require('playwright-core');

const page_html = '<!doctype html><meta charset="utf-8"><title>crust tileset check</title><script src="/check.js"></script>';
const server = createServer((request, response) => {
  const url = decodeURIComponent(new URL(request.url, 'http://x').pathname);
  if (process.env.CRUST_TEST_VERBOSE) console.log(`GET ${url}`);
  if (url === '/') return response.end(page_html);
  if (url === '/favicon.ico') {
    response.statusCode = 204;
    return response.end();
  }
  const file = url === '/check.js' ? bundle : url.startsWith('/tileset/') ? path.join(dir, url.slice('/tileset/'.length)) : null;
  if (!file || !path.resolve(file).startsWith(url === '/check.js' ? viewer : dir) || !existsSync(file) || !statSync(file).isFile()) {
    response.statusCode = 404;
    return response.end();
  }
  response.setHeader('Content-Type', file.endsWith('.js') ? 'text/javascript' : file.endsWith('.json') ? 'application/json' : 'application/octet-stream');
  createReadStream(file).pipe(response);
});
await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
const port = server.address().port;

const browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
let status = 0;
try {
  const page = await browser.newPage();
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('crash', () => errors.push('the page crashed'));
  if (process.env.CRUST_TEST_VERBOSE) page.on('console', (m) => console.log(`console.${m.type()}: ${m.text()}`));
  await page.goto(`http://127.0.0.1:${port}/`);
  const result = await page.evaluate(() => window.crustTilesetCheck('/tileset/tileset.json'));
  console.log(`tileset ${dir}: ${result.loadedTiles} of ${result.expectedTiles} tiles, ${result.triangles} of ` +
              `${result.expectedFaces} triangles, ${result.seconds.toFixed(1)} s, at most ${result.peakTilesInView} tiles in view, ` +
              `${(result.peakCachedBytes / 1048576).toFixed(0)} MiB cached`);
  if (resultJson) writeFileSync(resultJson, JSON.stringify(result, null, 1));
  if (errors.length) throw new Error(`console errors: ${errors.slice(0, 3).join(' | ')}`);
  if (result.expectedTiles === 0) throw new Error('the tileset has no tile');
  if (result.loadedTiles !== result.expectedTiles) throw new Error('not every tile was loaded');
  if (result.triangles !== result.expectedFaces) throw new Error('the tiles hold other triangles than tileset.json says');
} catch (e) {
  console.error(`FAILED: ${e.message}`);
  status = 1;
} finally {
  await browser.close();
  server.close();
}
process.exit(status);
