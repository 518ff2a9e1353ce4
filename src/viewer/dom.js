// Small DOM helpers and number formats shared by the report's sections.

/** An element: h('td', { class: 'num' }, 'text', childNode, ...). Null children are skipped. */
export function h(tag, attributes = {}, ...children) {
  const element = document.createElement(tag);
  setAttributes(element, attributes);
  appendChildren(element, children);
  return element;
}

const SVG_NS = 'http://www.w3.org/2000/svg';

/** An SVG element, like h(). */
export function svg(tag, attributes = {}, ...children) {
  const element = document.createElementNS(SVG_NS, tag);
  setAttributes(element, attributes);
  appendChildren(element, children);
  return element;
}

function setAttributes(element, attributes) {
  for (const [key, value] of Object.entries(attributes)) {
    if (value === null || value === undefined || value === false) continue;
    if (key.startsWith('on') && typeof value === 'function') element.addEventListener(key.slice(2), value);
    else element.setAttribute(key, value === true ? '' : String(value));
  }
}

function appendChildren(element, children) {
  for (const child of children.flat()) {
    if (child === null || child === undefined || child === false) continue;
    element.append(child instanceof Node ? child : String(child));
  }
}

export const isNumber = (value) => typeof value === 'number' && Number.isFinite(value);

/** An integer with thin-space thousands separators; other numbers with 3-4 significant digits. */
export function formatNumber(value) {
  if (value === null || value === undefined) return '–';
  if (typeof value === 'boolean') return value ? 'yes' : 'no';
  if (!isNumber(value)) return String(value);
  if (Number.isInteger(value)) return value.toLocaleString('en-US').replace(/,/g, '\u2009');
  const magnitude = Math.abs(value);
  if (magnitude >= 1000) return Math.round(value).toLocaleString('en-US').replace(/,/g, '\u2009');
  if (magnitude >= 1) return value.toFixed(magnitude >= 100 ? 1 : 3);
  return value.toPrecision(3);
}

/** Any JSON value: numbers as formatNumber, arrays as lists, objects as "key value" pairs. */
export function formatValue(value) {
  if (Array.isArray(value)) return value.length === 0 ? '–' : value.map(formatValue).join(', ');
  if (value !== null && typeof value === 'object') return Object.entries(value).map(([k, v]) => `${label(k)} ${formatValue(v)}`).join(' ');
  return formatNumber(value);
}

/** Bytes in B, KiB, MiB, GiB or TiB. */
export function formatBytes(bytes) {
  if (!isNumber(bytes)) return '–';
  const units = ['B', 'KiB', 'MiB', 'GiB', 'TiB'];
  let value = bytes;
  let unit = 0;
  while (Math.abs(value) >= 1024 && unit < units.length - 1) {
    value /= 1024;
    unit += 1;
  }
  return `${unit === 0 ? value : value.toFixed(value >= 100 ? 0 : 1)} ${units[unit]}`;
}

/** Seconds as ms below one second, as s below a minute, else as m:ss. */
export function formatSeconds(seconds) {
  if (!isNumber(seconds)) return '–';
  if (seconds === 0) return '0 s';
  if (seconds < 1) return `${(seconds * 1000).toFixed(seconds < 0.01 ? 2 : 0)} ms`;
  if (seconds < 60) return `${seconds.toFixed(2)} s`;
  const minutes = Math.floor(seconds / 60);
  return `${minutes}:${String(Math.round(seconds - 60 * minutes)).padStart(2, '0')} min`;
}

export function formatPercent(fraction) {
  if (!isNumber(fraction)) return '–';
  return `${(100 * fraction).toFixed(fraction < 0.1 ? 1 : 0)}%`;
}

/** "a_key_name" -> "a key name". */
export const label = (key) => key.replace(/_/g, ' ');

/** A table from a header row and body rows (arrays of cells: strings, nodes or {cell, class}). */
export function table(headers, rows, attributes = {}) {
  const cell = (tag, c) =>
    c !== null && typeof c === 'object' && !(c instanceof Node) ? h(tag, { class: c.class, colspan: c.colspan }, c.cell) : h(tag, {}, c);
  return h(
    'table',
    attributes,
    h('thead', {}, h('tr', {}, headers.map((c) => cell('th', c)))),
    h('tbody', {}, rows.map((row) => (row instanceof Node ? row : h('tr', {}, row.map((c) => cell('td', c)))))),
  );
}
