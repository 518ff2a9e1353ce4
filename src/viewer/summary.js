// The batch summary: the run's header and one table row per input, failures first with their
// error messages; each input links to its section below.
import { formatBytes, formatNumber, formatPercent, formatSeconds, h, isNumber, table } from './dom.js';
import { shareBar } from './plots.js';

const STATUS_ORDER = { FAILED: 0, busy: 1, skipped: 2, ok: 4 };
const statusRank = (status) => STATUS_ORDER[status] ?? 3;

/** The item indices in the table's order: failures first, then by position in the job. */
export function itemOrder(items) {
  return items.map((_, i) => i).sort((a, b) => statusRank(items[a].status) - statusRank(items[b].status) || a - b);
}

export const statusBadge = (status) => h('span', { class: `status status-${String(status).toLowerCase()}` }, status ?? '?');

/** The item's peak resident memory against the run's budget, as text and bar. */
function memoryCell(item, budget) {
  const peak = item.peak_rss_bytes;
  if (!isNumber(peak) || peak === 0) return '–';
  if (!isNumber(budget) || budget <= 0) return formatBytes(peak);
  return h('span', { class: 'memory-cell' }, shareBar(peak / budget, `${formatPercent(peak / budget)} of the budget`),
    ` ${formatBytes(peak)} of ${formatBytes(budget)}`);
}

export function runHeader(run) {
  const items = run.items ?? [];
  const failed = items.filter((i) => i.status === 'FAILED').length;
  const counts = Object.entries(items.reduce((c, i) => ({ ...c, [i.status]: (c[i.status] ?? 0) + 1 }), {}))
    .map(([status, n]) => `${n} ${status}`).join(', ');
  return h('header', { class: 'run-header' },
    h('h1', {}, 'crust report'),
    h('p', {}, run.job ? ['job ', h('code', {}, run.job)] : 'single reconstruction',
      run.created ? ` · ${run.created}` : '',
      isNumber(run.memory_budget_bytes) ? ` · memory budget ${formatBytes(run.memory_budget_bytes)}` : '',
      ` · ${items.length} input${items.length === 1 ? '' : 's'}${counts ? ` (${counts})` : ''}`),
    failed > 0 ? h('p', { class: 'error' }, `${failed} input${failed === 1 ? '' : 's'} failed: see the first rows`) : null);
}

export function batchTable(run) {
  const items = run.items ?? [];
  const budget = run.memory_budget_bytes;
  const ranks = Array.isArray(run.ranks) && run.ranks.length > 0;  // a job on several MPI ranks
  const rows = [];
  for (const i of itemOrder(items)) {
    const item = items[i];
    rows.push(h('tr', { class: item.status === 'ok' ? '' : 'not-ok' },
      h('td', {}, h('a', { href: `#item-${i}` }, item.input ?? `input ${i + 1}`)),
      h('td', {}, statusBadge(item.status)),
      h('td', { class: 'num' }, formatNumber(item.points)),
      h('td', { class: 'num' }, formatNumber(item.triangles)),
      h('td', { class: 'num' }, formatSeconds(item.seconds)),
      h('td', {}, memoryCell(item, budget)),
      h('td', { class: 'num' }, isNumber(item.output_bytes) && item.output_bytes > 0 ? formatBytes(item.output_bytes) : '–'),
      h('td', {}, (item.stages_reused ?? []).join(', ') || '–'),
      ranks ? h('td', { class: 'num' }, String(item.rank ?? 0)) : null));
    if (item.error) rows.push(h('tr', { class: 'error-row' }, h('td', { colspan: ranks ? 9 : 8 }, item.error)));
  }
  const headers = ['input', 'status', 'points', 'triangles', 'time', 'peak memory', 'output', 'stages reused'];
  return table(ranks ? [...headers, 'rank'] : headers, rows, { class: 'batch' });
}

/** A job run on several MPI ranks: one row per rank (host, inputs, points, time, peak memory, bytes sent). */
export function rankTable(run) {
  const ranks = Array.isArray(run.ranks) ? run.ranks : [];
  if (ranks.length === 0) return null;
  const rows = ranks.map((r) => [String(r.rank), r.host ?? '–', formatNumber(r.items), formatNumber(r.points),
    formatSeconds(r.seconds), isNumber(r.peak_rss_bytes) && r.peak_rss_bytes > 0 ? formatBytes(r.peak_rss_bytes) : '–',
    isNumber(r.bytes_sent) ? formatBytes(r.bytes_sent) : '–']);
  return table(['rank', 'host', 'inputs', 'points', 'time', 'peak memory', 'sent'], rows, { class: 'ranks' });
}
