// What report_test.mjs asserts, apart from the browser: the viewers' figures against the run's
// reports, and whether a screenshot shows something.

/**
 * @param run the RUN_JSON (items[i].report.inspection holds the expected figures)
 * @param embedded [{ item, role }] of the report's embedded files
 * @param shown window.crustReport.items
 * @returns { lines: what was compared, failures: messages }
 */
export function checkItems(run, embedded, shown) {
  const lines = [];
  const failures = [];
  (run.items ?? []).forEach((item, i) => {
    const name = `item ${i} (${item.input ?? '?'})`;
    const hasMesh = embedded.some((f) => f.item === i && (f.role === 'mesh' || f.role === 'tileset'));
    const got = shown[i] ?? null;
    if (!hasMesh) {
      if (got !== null) failures.push(`${name}: a viewer although no mesh is embedded`);
      lines.push(`${name}: ${item.status}, no viewer (no mesh embedded)`);
      return;
    }
    if (got === null) return failures.push(`${name}: a mesh is embedded but there is no viewer`);
    if ('error' in got || !Array.isArray(got.holes)) return failures.push(`${name}: the viewer failed: ${got.error ?? JSON.stringify(got)}`);
    const inspection = item.report?.inspection ?? {};
    const expected = {
      triangles: inspection.faces ?? item.report?.triangles ?? item.triangles,
      boundaryEdges: inspection.boundary_edges,
      nonManifoldEdges: inspection.non_manifold_edges,
    };
    for (const [key, want] of Object.entries(expected)) {
      if (want === undefined || want === null) {
        lines.push(`${name}: ${key} ${got[key]} (nothing to compare with)`);
      } else if (got[key] !== want) {
        const degenerate = key === 'triangles' && inspection.degenerate_faces > 0 ? ` (the report counts ${inspection.degenerate_faces} degenerate faces, which Draco's Edgebreaker encoder drops)` : '';
        failures.push(`${name}: ${key} ${got[key]} in the viewer, ${want} in the report${degenerate}`);
      }
    }
    const loops = inspection.largest_boundary_loops;
    if (Array.isArray(loops)) {
      const first = (got.holes ?? []).slice(0, loops.length);
      if (first.join() !== loops.join()) failures.push(`${name}: largest holes ${first.join(', ')} in the viewer, ${loops.join(', ')} in the report`);
    }
    lines.push(`${name}: ${got.triangles} triangles, ${got.boundaryEdges} boundary edges, ${got.nonManifoldEdges} non-manifold edges, `
      + `${got.holes.length} holes${got.holes.length ? ` (largest ${got.holes.slice(0, 5).join(', ')})` : ''}, ${got.vertices} welded vertices`
      + (inspection.vertices !== undefined ? ` (report: ${inspection.vertices})` : ''));
  });
  return { lines, failures };
}

/** The standard deviation of the grey levels (0-255) of a decoded PNG ({ width, height, data }). */
export function screenshotVariance(png) {
  const n = png.width * png.height;
  let sum = 0;
  let squares = 0;
  for (let p = 0; p < 4 * n; p += 4) {
    const grey = 0.299 * png.data[p] + 0.587 * png.data[p + 1] + 0.114 * png.data[p + 2];
    sum += grey;
    squares += grey * grey;
  }
  const mean = sum / n;
  return { stddev: Math.sqrt(Math.max(0, squares / n - mean * mean)), width: png.width, height: png.height };
}
