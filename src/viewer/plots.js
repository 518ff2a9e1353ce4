// SVG figures: a horizontal share bar, and memory over time (private and resident bytes,
// the budget as a horizontal line, the stages' starts as faint vertical lines named on hover).
import { formatBytes, formatPercent, formatSeconds, isNumber, svg } from './dom.js';

/** A bar of `fraction` (0..1) of its width, with the percentage as its tooltip. */
export function shareBar(fraction, tooltip = formatPercent(fraction)) {
  const f = isNumber(fraction) ? Math.max(0, Math.min(1, fraction)) : 0;
  return svg('svg', { class: 'share-bar', viewBox: '0 0 100 10', preserveAspectRatio: 'none', role: 'img' },
    svg('title', {}, tooltip),
    svg('rect', { class: 'share-bar-back', x: 0, y: 0, width: 100, height: 10 }),
    svg('rect', { class: fraction > 1 ? 'share-bar-over' : 'share-bar-fill', x: 0, y: 0, width: 100 * f, height: 10 }));
}

/** The largest number of an array (without spreading it: sample arrays can be long). */
const maxOf = (values) => values.reduce((m, v) => (isNumber(v) && v > m ? v : m), 0);

const WIDTH = 720;
const HEIGHT = 240;
const MARGIN = { left: 64, right: 16, top: 30, bottom: 30 };  // the legend goes above the plot

/** Round steps for an axis from 0 to `max`: about `count` of them. */
function ticks(max, count, unit = 1) {
  const raw = max / count / unit;
  const power = 10 ** Math.floor(Math.log10(raw || 1));
  const step = unit * power * ([1, 2, 5, 10].find((m) => m * power >= raw) ?? 10);
  const out = [];
  for (let v = 0; v <= max * 1.0001; v += step) out.push(v);
  return out;
}

/**
 * @param samples { seconds: [], private_bytes: [], rss_bytes: [] }
 * @param budget the memory budget in bytes (or null)
 * @param stages [{ name, start, seconds }]
 * @returns an <svg>, or null without samples
 */
export function memoryPlot(samples, budget, stages = []) {
  const t = samples?.seconds ?? [];
  if (t.length < 2) return null;
  const series = [
    { key: 'private_bytes', name: 'private', class: 'line-private' },
    { key: 'rss_bytes', name: 'resident (RSS)', class: 'line-rss' },
  ].filter((s) => Array.isArray(samples[s.key]) && samples[s.key].length === t.length);
  const peak = Math.max(1, ...series.map((s) => maxOf(samples[s.key])));
  // The budget is drawn when it fits a scale where the lines stay readable; else it is named.
  const budgetShown = isNumber(budget) && budget > 0 && budget <= 3 * peak;
  const yMax = 1.08 * Math.max(peak, budgetShown ? budget : 0);
  const tMax = Math.max(maxOf(t), ...stages.map((s) => (s.start ?? 0) + (s.seconds ?? 0)));
  const x = (v) => MARGIN.left + ((WIDTH - MARGIN.left - MARGIN.right) * v) / (tMax || 1);
  const y = (v) => HEIGHT - MARGIN.bottom - ((HEIGHT - MARGIN.top - MARGIN.bottom) * v) / yMax;

  const plot = svg('svg', { class: 'memory-plot', viewBox: `0 0 ${WIDTH} ${HEIGHT}`, role: 'img' },
    svg('title', {}, 'memory over time'));
  for (const v of ticks(yMax, 4, 1024 * 1024)) {
    plot.append(svg('line', { class: 'grid', x1: MARGIN.left, x2: WIDTH - MARGIN.right, y1: y(v), y2: y(v) }),
      svg('text', { class: 'axis', x: MARGIN.left - 6, y: y(v) + 4, 'text-anchor': 'end' }, formatBytes(v)));
  }
  for (const v of ticks(tMax, 6)) {
    plot.append(svg('text', { class: 'axis', x: x(v), y: HEIGHT - MARGIN.bottom + 16, 'text-anchor': 'middle' }, formatSeconds(v)));
  }
  for (const stage of stages) {
    if (!isNumber(stage.start)) continue;
    plot.append(svg('g', { class: 'stage-mark' },
      svg('title', {}, `${stage.name}: from ${formatSeconds(stage.start)}, ${formatSeconds(stage.seconds)}`),
      svg('line', { class: 'stage-line', x1: x(stage.start), x2: x(stage.start), y1: MARGIN.top, y2: HEIGHT - MARGIN.bottom }),
      svg('rect', { class: 'stage-hit', x: x(stage.start) - 3, y: MARGIN.top, width: 6, height: HEIGHT - MARGIN.top - MARGIN.bottom }),
      svg('text', { class: 'stage-label', x: x(stage.start) + 4, y: MARGIN.top + 10 }, stage.name)));
  }
  if (budgetShown) {
    plot.append(svg('line', { class: 'budget', x1: MARGIN.left, x2: WIDTH - MARGIN.right, y1: y(budget), y2: y(budget) }),
      svg('text', { class: 'budget-label', x: WIDTH - MARGIN.right - 4, y: y(budget) - 4, 'text-anchor': 'end' }, `budget ${formatBytes(budget)}`));
  } else if (isNumber(budget) && budget > 0) {
    plot.append(svg('text', { class: 'budget-label', x: WIDTH - MARGIN.right, y: 14, 'text-anchor': 'end' },
      `budget ${formatBytes(budget)} (peak ${formatPercent(peak / budget)} of it)`));
  }
  series.forEach((s, n) => {
    const values = samples[s.key];
    const points = t.map((v, i) => `${x(v).toFixed(1)},${y(values[i]).toFixed(1)}`).join(' ');
    plot.append(svg('polyline', { class: s.class, points }),
      svg('text', { class: `legend ${s.class}`, x: MARGIN.left + 240 * n, y: 14 }, `${s.name}, peak ${formatBytes(maxOf(values))}`));
  });
  plot.append(svg('line', { class: 'axis-line', x1: MARGIN.left, x2: MARGIN.left, y1: MARGIN.top, y2: HEIGHT - MARGIN.bottom }),
    svg('line', { class: 'axis-line', x1: MARGIN.left, x2: WIDTH - MARGIN.right, y1: HEIGHT - MARGIN.bottom, y2: HEIGHT - MARGIN.bottom }));
  return plot;
}
