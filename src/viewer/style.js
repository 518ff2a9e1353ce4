// The report's style sheet, injected by the bundle (the HTML head the C++ side writes has none).
const CSS = `
:root { --fg: #1d232b; --muted: #6a7480; --line: #dde1e6; --bad: #c62828; --ok: #2e7d32; --accent: #1f6fd1; }
body { margin: 0; font: 14px/1.45 system-ui, -apple-system, "Segoe UI", sans-serif; color: var(--fg); background: #fff; }
main { max-width: 1200px; margin: 0 auto; padding: 16px 24px 48px; }
h1 { font-size: 22px; margin: 8px 0 4px; }
h2 { font-size: 18px; margin: 36px 0 8px; padding-top: 12px; border-top: 2px solid var(--line); word-break: break-all; }
h3 { font-size: 15px; margin: 20px 0 6px; }
h4 { font-size: 13px; margin: 8px 0 4px; color: var(--muted); font-weight: 600; }
code { font: 12px ui-monospace, monospace; }
a { color: var(--accent); text-decoration: none; }
a:hover { text-decoration: underline; }
.error { color: var(--bad); }
.note { color: var(--muted); font-style: italic; }
table { border-collapse: collapse; margin: 4px 0; }
th, td { padding: 3px 8px; border-bottom: 1px solid var(--line); text-align: left; vertical-align: top; }
thead th { font-size: 12px; color: var(--muted); font-weight: 600; border-bottom: 1px solid #b9c0c8; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
table.batch td:first-child { word-break: break-all; }
tr.not-ok td { background: #fff5f5; }
tr.error-row td { color: var(--bad); background: #fff5f5; font-family: ui-monospace, monospace; font-size: 12px; padding-left: 24px; }
table.figures th { font-weight: normal; color: var(--muted); }
td.fields { font-size: 12px; color: var(--muted); }
.field { display: inline-block; margin-right: 10px; white-space: nowrap; }
.field b { color: var(--fg); font-weight: 500; }
td.total { font-weight: 600; }
.status { display: inline-block; padding: 0 6px; border-radius: 3px; font-size: 12px; font-weight: 600; background: #eceff1; }
.status-ok { background: #e6f4e7; color: var(--ok); }
.status-failed { background: #fde7e7; color: var(--bad); }
.share-bar { width: 90px; height: 10px; vertical-align: middle; }
.share-bar-back { fill: #eceff1; }
.share-bar-fill { fill: var(--accent); }
.share-bar-over { fill: var(--bad); }
.share, .memory-cell { white-space: nowrap; }
.columns { display: flex; flex-wrap: wrap; gap: 8px 40px; align-items: flex-start; }
.memory-plot { width: 100%; max-width: 720px; height: auto; font-size: 11px; }
.memory-plot .grid { stroke: #eceff1; }
.memory-plot .axis { fill: var(--muted); }
.memory-plot .axis-line { stroke: #9aa3ad; }
.memory-plot polyline { fill: none; stroke-width: 1.6; }
.memory-plot .line-private { stroke: var(--accent); fill: var(--accent); }
.memory-plot .line-rss { stroke: #e0892b; fill: #e0892b; }
.memory-plot polyline.line-private, .memory-plot polyline.line-rss { fill: none; }
.memory-plot text.legend { stroke: none; }
.memory-plot .budget { stroke: var(--bad); stroke-dasharray: 6 4; }
.memory-plot .budget-label { fill: var(--bad); }
.memory-plot .stage-line { stroke: #c3c9d0; stroke-width: 0.8; stroke-dasharray: 2 3; }
.memory-plot .stage-hit { fill: transparent; }
.memory-plot .stage-label { fill: var(--fg); visibility: hidden; }
.memory-plot .stage-mark:hover .stage-label { visibility: visible; }
.memory-plot .stage-mark:hover .stage-line { stroke: var(--fg); stroke-dasharray: none; }
.viewer { border: 1px solid var(--line); border-radius: 4px; }
.viewer-toolbar { display: flex; flex-wrap: wrap; gap: 6px; padding: 6px; border-bottom: 1px solid var(--line); }
.viewer-toolbar button, .holes button { font: inherit; font-size: 12px; padding: 2px 8px; border: 1px solid #b9c0c8; border-radius: 3px; background: #fff; cursor: pointer; }
.viewer-toolbar button[aria-pressed="true"] { background: #dce9fb; border-color: var(--accent); }
.viewer-status { padding: 4px 8px; font-size: 12px; color: var(--muted); }
.viewer-status.error { color: var(--bad); }
.swatch { display: inline-block; width: 10px; height: 10px; margin-right: 4px; border-radius: 2px; vertical-align: -1px; }
.swatch.boundary { background: #e4572e; }
.swatch.non-manifold { background: #d62dd6; }
.viewer-body { display: flex; }
.viewer-frame { flex: 1; min-width: 0; }
.viewer-canvas { display: block; width: 100%; height: 480px; cursor: grab; touch-action: none; }
.viewer-side { width: 170px; max-height: 480px; overflow-y: auto; border-left: 1px solid var(--line); padding: 4px 8px; font-size: 12px; }
.holes ol { margin: 0; padding-left: 28px; }
.holes li { margin: 2px 0; }
.holes button.selected { background: #fff3c4; border-color: #ffc400; }
`;

export function injectStyle() {
  const style = document.createElement('style');
  style.textContent = CSS;
  document.head.append(style);
}
