// Bundles the report viewer (src/viewer/*.js) into OUT/crust-report.js with esbuild: one
// classic script (IIFE) holding three.js, its loaders, 3d-tiles-renderer and the Draco decoder
// (its JS wrapper as text and its wasm binary as bytes), so a report needs nothing else.
//
//   node src/viewer/build.mjs OUT     (OUT/node_modules installed by build.sh)
import { createRequire } from 'node:module';
import { statSync } from 'node:fs';
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const out = process.argv[2];
if (!out) {
  console.error('usage: node build.mjs OUT_DIR (with OUT_DIR/node_modules; see build.sh)');
  process.exit(2);
}
const src = path.dirname(fileURLToPath(import.meta.url));
const outDir = path.resolve(out);
const nodeModules = path.join(outDir, 'node_modules');
const require = createRequire(path.join(outDir, 'package.json'));
const esbuild = require('esbuild');

// `import x from 'draco-decoder:NAME'` gives the file NAME of three's Draco decoder folder:
// a string for .js files, a Uint8Array for the .wasm binary.
const dracoDecoderFiles = {
  name: 'draco-decoder-files',
  setup(build) {
    const dir = path.join(nodeModules, 'three', 'examples', 'jsm', 'libs', 'draco');
    build.onResolve({ filter: /^draco-decoder:/ }, (args) => ({
      path: path.join(dir, args.path.slice('draco-decoder:'.length)),
      namespace: 'draco-decoder',
    }));
    build.onLoad({ filter: /.*/, namespace: 'draco-decoder' }, async (args) => ({
      contents: await readFile(args.path),
      loader: args.path.endsWith('.wasm') ? 'binary' : 'text',
    }));
  },
};

const outfile = path.join(outDir, 'crust-report.js');
const started = performance.now();
// Both bundles: one classic script each, the Draco decoder inside.
const classicScript = {
  bundle: true,
  format: 'iife',
  platform: 'browser',
  target: 'es2022',
  minify: true,
  legalComments: 'eof',
  nodePaths: [nodeModules],
  // A classic script has no import.meta; three's DRACOLoader builds its default decoder URLs
  // from import.meta.url when the module loads, so give it a virtual base (draco_loader.js
  // answers those URLs from the bundle).
  define: { 'import.meta.url': JSON.stringify('crust-embedded://bundle/three/') },
  plugins: [dracoDecoderFiles],
  logLevel: 'warning',
};
await esbuild.build({ ...classicScript, entryPoints: [path.join(src, 'main.js')], outfile });
// The tileset check of tests/browser/tileset_test.mjs (a page of its own, not inlined).
await esbuild.build({
  ...classicScript,
  entryPoints: [path.join(src, 'tileset_check.js')],
  outfile: path.join(outDir, 'crust-tileset-check.js'),
});
// crust writes the bundle verbatim into a <script> element, which these would end early.
const text = await readFile(outfile, 'utf8');
for (const bad of ['</script', '<!--']) {
  if (text.toLowerCase().includes(bad)) throw new Error(`${outfile} contains "${bad}": it cannot be inlined in <script>`);
}
const kib = statSync(outfile).size / 1024;
const seconds = (performance.now() - started) / 1000;
console.log(`crust-report: ${outfile} ${kib.toFixed(0)} KiB (esbuild ${seconds.toFixed(2)} s)`);
