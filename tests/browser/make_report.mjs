// Assembles a report.html the way `crust report` writes it (the fixed head, the crust-run and
// crust-files JSON blocks with "</" escaped as "<\/", the bundle verbatim), for developing the
// viewer and for the browser test when no C++-written report is at hand.
//
//   node tests/browser/make_report.mjs --run RUN.json --bundle crust-report.js --out report.html
//        [--mesh ITEM=FILE.drc|.ply] [--tileset ITEM=DIR] [--points ITEM=FILE.off|.xyz]
//        [--omit ITEM:ROLE=REASON] ...
// ITEM is the 0-based index into RUN.json's items. --tileset embeds DIR/tileset.json and the
// tiles it references; --points embeds the vertices of an OFF file or the x y z columns of a
// text file as "xyz32" (float32 little-endian).
import { readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';

function usage(message) {
  console.error(`make_report: ${message}`);
  console.error('usage: node make_report.mjs --run RUN.json --bundle crust-report.js --out report.html [--mesh I=F] [--tileset I=DIR] [--points I=F] [--omit I:ROLE=REASON]');
  process.exit(2);
}

const options = { mesh: [], tileset: [], points: [], omit: [] };
const args = process.argv.slice(2);
for (let i = 0; i < args.length; i += 2) {
  const key = args[i].replace(/^--/, '');
  if (args[i + 1] === undefined) usage(`${args[i]} needs a value`);
  if (Array.isArray(options[key])) options[key].push(args[i + 1]);
  else if (['run', 'bundle', 'out'].includes(key)) options[key] = args[i + 1];
  else usage(`unknown option ${args[i]}`);
}
if (!options.run || !options.bundle || !options.out) usage('--run, --bundle and --out are needed');

const split = (value, separator) => {
  const at = value.indexOf(separator);
  if (at < 0) usage(`"${value}" has no "${separator}"`);
  return [value.slice(0, at), value.slice(at + 1)];
};
const base64 = (bytes) => Buffer.from(bytes).toString('base64');

/** The x, y, z of every point of an OFF file or of a text file of x y z [...] lines, as float32. */
function pointsAsXyz32(file) {
  const words = readFileSync(file, 'utf8').split(/\s+/).filter(Boolean);
  let values;
  if (/^N?C?OFF$/.test(words[0])) {
    const count = Number(words[1]);
    values = words.slice(4, 4 + 3 * count).map(Number);
  } else {
    const lines = readFileSync(file, 'utf8').split('\n').map((l) => l.trim().split(/[\s,;]+/)).filter((l) => l.length >= 3 && !Number.isNaN(Number(l[0])));
    values = lines.flatMap((l) => l.slice(0, 3).map(Number));
  }
  const floats = new Float32Array(values);
  return new Uint8Array(floats.buffer);
}

function contentUris(node) {
  const own = node.content?.uri ?? node.content?.url;
  return [...(own ? [own] : []), ...(node.children ?? []).flatMap(contentUris)];
}

const files = [];
const omitted = [];
for (const spec of options.mesh) {
  const [item, file] = split(spec, '=');
  const format = path.extname(file).slice(1).toLowerCase();
  files.push({ item: Number(item), role: 'mesh', name: path.basename(file), format, base64: base64(readFileSync(file)) });
}
for (const spec of options.tileset) {
  const [item, dir] = split(spec, '=');
  const text = readFileSync(path.join(dir, 'tileset.json'));
  files.push({ item: Number(item), role: 'tileset', name: 'tileset.json', format: 'tileset', base64: base64(text) });
  for (const uri of contentUris(JSON.parse(text).root)) {
    files.push({ item: Number(item), role: 'tile', name: uri, format: path.extname(uri).slice(1), base64: base64(readFileSync(path.join(dir, uri))) });
  }
}
for (const spec of options.points) {
  const [item, file] = split(spec, '=');
  files.push({ item: Number(item), role: 'points', name: path.basename(file), format: 'xyz32', base64: base64(pointsAsXyz32(file)) });
}
for (const spec of options.omit) {
  const [where, reason] = split(spec, '=');
  const [item, role] = split(where, ':');
  omitted.push({ item: Number(item), role, reason });
}

const block = (value) => JSON.stringify(value).replace(/<\//g, '<\\/');
const run = JSON.parse(readFileSync(options.run, 'utf8'));
const html = '<!doctype html><html><head><meta charset="utf-8"><title>crust report</title></head><body>\n'
  + `<script type="application/json" id="crust-run">${block(run)}</script>\n`
  + `<script type="application/json" id="crust-files">${block({ files, omitted })}</script>\n`
  + `<script>${readFileSync(options.bundle, 'utf8')}</script>\n`
  + '</body></html>\n';
writeFileSync(options.out, html);
console.log(`make_report: ${options.out} ${(html.length / 1024).toFixed(0)} KiB, ${files.length} files embedded`);
