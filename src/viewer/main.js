// crust's HTML run report: the entry of crust-report.js. The page crust writes holds only two
// JSON blocks (crust-run: the run; crust-files: the embedded meshes and points) and this
// script; it builds everything else. For tests it sets
//   window.crustReport = { ready, items }
// ready: a promise resolved (with crustReport) once every viewer has loaded its geometry and
// drawn it; items[i]: { triangles, boundaryEdges, nonManifoldEdges, holes, vertices } of item
// i's viewer ({ error } if it failed), null for an item without one.
import { EmbeddedFiles, readJsonBlock } from './embedded_files.js';
import { h, isNumber } from './dom.js';
import { inspectionFigures, overview, preprocessingFigures, stageTable } from './item_tables.js';
import { itemViewer } from './item_viewer.js';
import { memoryPlot } from './plots.js';
import { batchTable, rankTable, runHeader, statusBadge } from './summary.js';
import { injectStyle } from './style.js';

/** One input's section; returns it with its viewer's promise (or null). */
function itemSection(run, files, index) {
  const item = run.items[index];
  const report = item.report;
  const section = h('section', { class: 'item', id: `item-${index}` },
    h('h2', {}, `${index + 1}. ${item.input ?? 'input'} `, statusBadge(item.status)),
    item.output ? h('p', {}, 'output ', h('code', {}, item.output)) : null,
    item.error ? h('p', { class: 'error' }, item.error) : null);
  if (report) {
    const stages = Array.isArray(report.stages) ? report.stages : [];
    const budget = isNumber(report.memory_budget_bytes) ? report.memory_budget_bytes : run.memory_budget_bytes;
    const plot = memoryPlot(report.memory_samples, budget, stages);
    const preprocessing = preprocessingFigures(report);
    section.append(overview(report));
    if (stages.length > 0) section.append(h('h3', {}, 'stages'), stageTable(stages));
    if (plot) section.append(h('h3', {}, 'memory'), plot);
    if (report.inspection) section.append(h('h3', {}, 'inspection'), inspectionFigures(report.inspection));
    if (preprocessing) section.append(h('h3', {}, 'preprocessing'), preprocessing);
  }
  const view = h('div', { class: 'view' });
  section.append(h('h3', {}, '3D view'), view);
  return { section, viewer: itemViewer(view, files, index, item) };
}

function start() {
  injectStyle();
  const page = h('main', {});
  document.body.prepend(page);
  let run;
  let files;
  try {
    run = readJsonBlock('crust-run');
    files = new EmbeddedFiles(readJsonBlock('crust-files'));
    if (!run || !Array.isArray(run.items)) throw new Error('the report has no crust-run block with items');
  } catch (error) {
    page.append(h('h1', {}, 'crust report'), h('p', { class: 'error' }, error.message));
    window.crustReport = { ready: Promise.reject(error), items: [] };
    throw error;
  }
  page.append(runHeader(run), h('h2', {}, 'inputs'), batchTable(run));
  const ranks = rankTable(run);
  if (ranks) page.append(h('h2', {}, 'ranks'), ranks);
  const report = { ready: null, items: run.items.map(() => null) };
  window.crustReport = report;
  const viewers = run.items.map((_, index) => {
    const { section, viewer } = itemSection(run, files, index);
    page.append(section);
    return viewer;
  });
  report.ready = Promise.all(viewers.map((viewer, index) => viewer && viewer.then((result) => { report.items[index] = result; })))
    .then(() => report);
}

start();
