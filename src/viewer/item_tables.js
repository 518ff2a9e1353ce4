// The figures of one input's report: the run's own summary, the stage table with each stage's
// share of the time, the inspection (topology, boundary loops, components, distances), and
// what preprocessing removed or moved. Every field may be missing.
import { formatBytes, formatNumber, formatPercent, formatSeconds, formatValue, h, isNumber, label, table } from './dom.js';
import { shareBar } from './plots.js';

const isObject = (v) => v !== null && typeof v === 'object' && !Array.isArray(v);

/** A list of "key value" for the fields of `record` not in `skip`. */
function fieldList(record, skip = []) {
  const entries = Object.entries(record).filter(([k, v]) => !skip.includes(k) && !isObject(v));
  return entries.map(([k, v]) => h('span', { class: 'field' }, `${label(k)} `, h('b', {}, formatValue(v))));
}

/** A two-column table of figures: [label, value] rows with the value formatted. */
function figureTable(rows, attributes = {}) {
  return h('table', { class: `figures ${attributes.class ?? ''}` },
    h('tbody', {}, rows.map(([name, value]) => h('tr', {}, h('th', {}, name), h('td', { class: 'num' }, value)))));
}

export function overview(report) {
  const bytes = ['peak_rss_bytes', 'peak_private_bytes', 'workdir_peak_bytes', 'memory_budget_bytes'];
  const keys = ['points_in_file', 'points', 'vertices', 'triangles', ...bytes, 'core_bytes_per_point', 'workdir_bytes_per_point'];
  const rows = keys.filter((k) => report[k] !== undefined)
    .map((k) => [label(k.replace(/_bytes$/, '')), bytes.includes(k) ? formatBytes(report[k]) : formatNumber(report[k])]);
  return figureTable(rows, { class: 'overview' });
}

export function stageTable(stages) {
  const total = stages.reduce((sum, s) => sum + (isNumber(s.seconds) ? s.seconds : 0), 0);
  const rows = stages.map((s) => [
    s.name ?? '?',
    { cell: formatSeconds(s.start), class: 'num' },
    { cell: formatSeconds(s.seconds), class: 'num' },
    { cell: h('span', { class: 'share' }, shareBar(total > 0 ? s.seconds / total : 0), ` ${formatPercent(total > 0 ? s.seconds / total : 0)}`) },
    { cell: fieldList(s, ['name', 'seconds', 'start']), class: 'fields' },
  ]);
  rows.push([{ cell: 'total', class: 'total' }, '', { cell: formatSeconds(total), class: 'num total' }, '', '']);
  return table(['stage', 'start', 'time', 'share', 'counts'], rows, { class: 'stages' });
}

const TOPOLOGY = [
  'vertices', 'referenced_vertices', 'faces', 'edges', 'degenerate_faces', 'duplicate_faces', 'non_manifold_edges',
  'non_manifold_vertices', 'boundary_edges', 'boundary_loops', 'largest_boundary_loops', 'components',
  'euler_characteristic', 'orientation_consistent', 'inconsistent_edges', 'closed_manifold', 'used_input_fraction',
];

export function inspectionFigures(inspection) {
  const value = (k, v) => (k.endsWith('fraction') && isNumber(v) ? formatPercent(v) : formatValue(v));
  const topology = TOPOLOGY.filter((k) => inspection[k] !== undefined).map((k) => [label(k), value(k, inspection[k])]);
  const parts = [h('div', {}, h('h4', {}, 'topology'), figureTable(topology))];
  const components = inspection.largest_components;
  if (Array.isArray(components) && components.length > 0) {
    const keys = [...new Set(components.flatMap((c) => Object.keys(c)))];
    parts.push(h('div', {}, h('h4', {}, 'largest components'),
      table(keys.map(label), components.map((c) => keys.map((k) => ({ cell: formatValue(c[k]), class: 'num' }))), { class: 'components' })));
  }
  // Whatever else there is: the distances to a reference (Chamfer, Hausdorff, F-scores...).
  const other = Object.entries(inspection).filter(([k]) => !TOPOLOGY.includes(k) && k !== 'largest_components')
    .flatMap(([k, v]) => (isObject(v) ? Object.entries(v).map(([k2, v2]) => [`${label(k)}: ${label(k2)}`, v2]) : [[label(k), v]]))
    .map(([k, v]) => [k, formatValue(v)]);
  if (other.length > 0) parts.push(h('div', {}, h('h4', {}, 'distances and other figures'), figureTable(other)));
  return h('div', { class: 'columns' }, parts);
}

// The stages that remove, merge or move input points.
const PREPROCESSING = ['grid', 'outliers', 'analyse', 'denoise', 'decimate', 'prepare', 'stray_components', 'replay', 'exact', 'translate_back'];

export function preprocessingFigures(report) {
  const inFile = report.points_in_file;
  const reasons = Object.keys(report).filter((k) => k.startsWith('not_vertex_'));
  const rows = reasons.map((k) => [label(k.slice('not_vertex_'.length)), `${formatNumber(report[k])}${isNumber(inFile) && inFile > 0 && report[k] > 0 ? ` (${formatPercent(report[k] / inFile)})` : ''}`]);
  if (isNumber(report.vertices)) rows.push(['vertices', formatNumber(report.vertices)]);
  const parts = [];
  if (rows.length > 0) {
    parts.push(h('div', {}, h('h4', {}, `input points that are not vertices${isNumber(inFile) ? ` (of ${formatNumber(inFile)})` : ''}`), figureTable(rows)));
  }
  const stages = (report.stages ?? []).filter((s) => PREPROCESSING.includes(s.name) || /denoise|outlier|stray/.test(s.name ?? ''));
  if (stages.length > 0) {
    parts.push(h('div', {}, h('h4', {}, 'preprocessing stages'),
      table(['stage', 'removed, merged or moved'], stages.map((s) => [s.name, { cell: fieldList(s, ['name', 'seconds', 'start']), class: 'fields' }]), { class: 'stages' })));
  }
  return parts.length > 0 ? h('div', { class: 'columns' }, parts) : null;
}
