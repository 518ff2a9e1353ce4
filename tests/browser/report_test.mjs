// The HTML report in a real browser: opens REPORT_HTML from file:// in headless Chromium (no
// network), waits for window.crustReport.ready and checks
// - no console error, no page error, no request other than the file itself;
// - every item with an embedded mesh or tileset has a viewer, and its scene has the report's
//   triangles (inspection.faces), boundary edges, non-manifold edges and largest hole sizes;
// - the first viewer's screenshot (SCREENSHOT_PNG) is not blank.
//
//   node tests/browser/report_test.mjs REPORT_HTML SCREENSHOT_PNG [--expect-json RUN_JSON] [--page PAGE_PNG]
//
// --page also writes a screenshot of the whole page (the README's picture).
//
// RUN_JSON (default: the page's own crust-run block) holds the expected figures. playwright-core
// and pngjs come from CRUST_NODE_MODULES (default: build/viewer/node_modules, where
// src/viewer/build.sh installs them). Exit 0: passed, 1: failed, 77: skipped (no Chromium).
import { existsSync, readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { checkItems, screenshotVariance } from './report_checks.mjs';

const CHROMIUM = '/usr/bin/chromium';
const TIMEOUT_MS = 120_000;
// Headless on a closed network: no background requests; WebGL through SwiftShader (software).
const CHROMIUM_ARGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
];

function fail(message) {
  console.error(`FAILED: ${message}`);
  process.exit(1);
}

const args = process.argv.slice(2);
const expectAt = args.indexOf('--expect-json');
const expectJson = expectAt >= 0 ? args.splice(expectAt, 2)[1] : null;
const pageAt = args.indexOf('--page');
const pagePng = pageAt >= 0 ? args.splice(pageAt, 2)[1] : null;
if (args.length !== 2 || (expectAt >= 0 && !expectJson) || (pageAt >= 0 && !pagePng)) {
  console.error('usage: node report_test.mjs REPORT_HTML SCREENSHOT_PNG [--expect-json RUN_JSON] [--page PAGE_PNG]');
  process.exit(2);
}
const [reportHtml, screenshotPng] = args.map((a) => path.resolve(a));
if (!existsSync(reportHtml)) fail(`${reportHtml} does not exist`);
if (!existsSync(CHROMIUM)) {
  console.log(`SKIPPED: chromium not found at ${CHROMIUM} (apt-get install chromium)`);
  process.exit(77);
}

const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const nodeModules = process.env.CRUST_NODE_MODULES ?? path.join(repo, 'build', 'viewer', 'node_modules');
if (!existsSync(path.join(nodeModules, 'playwright-core'))) {
  fail(`no playwright-core in ${nodeModules}: run src/viewer/build.sh build/viewer or set CRUST_NODE_MODULES`);
}
const require = createRequire(path.join(nodeModules, 'crust-report-test.js'));
const { chromium } = require('playwright-core');
const { PNG } = require('pngjs');

/** Waits for crustReport.ready (or a page error, or the timeout): { items } or { error }. */
async function waitForReport(page, pageFailure) {
  let timer;
  const result = await Promise.race([
    pageFailure,
    page.evaluate(async () => {
      try {
        while (!window.crustReport?.ready) await new Promise((resolve) => setTimeout(resolve, 50));
        const report = await window.crustReport.ready;
        return { items: report.items };
      } catch (error) {
        return { error: String(error?.message ?? error) };
      }
    }),
    new Promise((resolve) => {
      timer = setTimeout(() => resolve({ error: `crustReport.ready not resolved after ${TIMEOUT_MS / 1000} s` }), TIMEOUT_MS);
    }),
  ]);
  clearTimeout(timer);
  return result;
}

/** Opens the report and checks it; the problems found are pushed to `problems`. */
async function checkReport(browser, problems) {
  const started = Date.now();
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const reportUrl = pathToFileURL(reportHtml).href;
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console error: ${m.text()}`); });
  let pageFailed;
  const pageFailure = new Promise((resolve) => { pageFailed = resolve; });
  page.on('pageerror', (e) => {
    problems.push(`page error: ${e.message.slice(0, 500)}`);
    pageFailed({ error: 'the page threw an error' });
  });
  page.on('request', (r) => {
    if (r.url() !== reportUrl && !r.url().startsWith('blob:') && !r.url().startsWith('data:')) problems.push(`request for ${r.url()}`);
  });
  await page.goto(reportUrl);
  const result = await waitForReport(page, pageFailure);
  const loadedMs = Date.now() - started;
  if (result.error) return problems.push(result.error);

  const run = expectJson ? JSON.parse(readFileSync(expectJson, 'utf8'))
    : await page.evaluate(() => JSON.parse(document.getElementById('crust-run').textContent));
  const embedded = await page.evaluate(() => {
    const block = JSON.parse(document.getElementById('crust-files')?.textContent ?? '{}');
    return (block.files ?? []).map((f) => ({ item: f.item, role: f.role }));
  });
  const { lines, failures } = checkItems(run, embedded, result.items);
  problems.push(...failures);
  lines.forEach((line) => console.log(line));

  const canvas = page.locator('.viewer-canvas').first();
  if ((await canvas.count()) === 0) return problems.push('no viewer on the page to take a screenshot of');
  await canvas.scrollIntoViewIfNeeded();
  await canvas.screenshot({ path: screenshotPng });
  const { stddev, width, height } = screenshotVariance(PNG.sync.read(readFileSync(screenshotPng)));
  console.log(`screenshot ${screenshotPng}: ${width} x ${height}, grey-level standard deviation ${stddev.toFixed(1)}`);
  if (stddev < 5) problems.push(`the first viewer looks blank (grey-level standard deviation ${stddev.toFixed(2)} < 5)`);
  console.log(`report loaded and drawn in ${(loadedMs / 1000).toFixed(1)} s`);
  if (pagePng) {
    await page.evaluate(() => window.scrollTo(0, 0));
    await page.screenshot({ path: path.resolve(pagePng), fullPage: true });
    console.log(`page screenshot ${path.resolve(pagePng)}`);
  }
}

const problems = [];
const browser = await chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
try {
  await checkReport(browser, problems);
} finally {
  await browser.close();
}
if (problems.length > 0) fail(problems.join('\n  '));
console.log('PASSED');
