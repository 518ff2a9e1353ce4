// The edge topology of the shown mesh, counted as `crust inspect` counts it:
// - vertices are welded by position first (Draco's decoder may split a vertex into several
//   points, and a tileset repeats the vertices its tiles share);
// - triangles with a repeated vertex add no edge;
// - an edge with one triangle is a boundary edge, one with more than two is non-manifold;
// - a boundary loop is a connected component of the graph of boundary edges (two loops touching
//   at a vertex are one), its size is its number of edges.

/**
 * One indexed triangle list from mesh parts.
 * @param parts [{ positions: Float32Array of x, y, z; index: integer array or null (triangle
 *   soup); matrix: THREE.Matrix4 into the common frame, or null }]
 * @param step  > 0: vertices whose positions (after the matrix) round to the same multiple of
 *   `step` are one; 0: vertices with exactly equal positions are one; null: no welding.
 * @returns { positions: Float64Array (common frame), vertexCount, triangles: Uint32Array,
 *   vertexIds: per part, the welded id of each of its vertices }
 */
export function weldParts(parts, step) {
  const keys = new Map();
  const coordinates = [];
  const vertexIds = [];
  let vertexCount = 0;
  for (const part of parts) {
    const p = part.positions;
    const e = part.matrix ? part.matrix.elements : null;
    const ids = new Uint32Array(p.length / 3);
    for (let i = 0; i < ids.length; i++) {
      let x = p[3 * i];
      let y = p[3 * i + 1];
      let z = p[3 * i + 2];
      if (e) {
        [x, y, z] = [e[0] * x + e[4] * y + e[8] * z + e[12], e[1] * x + e[5] * y + e[9] * z + e[13], e[2] * x + e[6] * y + e[10] * z + e[14]];
      }
      let id;
      if (step === null) {
        id = vertexCount++;
      } else {
        const key = step > 0 ? `${Math.round(x / step)} ${Math.round(y / step)} ${Math.round(z / step)}` : `${x} ${y} ${z}`;
        id = keys.get(key);
        if (id !== undefined) {
          ids[i] = id;
          continue;
        }
        id = vertexCount++;
        keys.set(key, id);
      }
      coordinates.push(x, y, z);
      ids[i] = id;
    }
    vertexIds.push(ids);
  }
  let triangleCorners = 0;
  for (const part of parts) triangleCorners += part.index ? part.index.length : part.positions.length / 3;
  const triangles = new Uint32Array(triangleCorners);
  let k = 0;
  parts.forEach((part, n) => {
    const ids = vertexIds[n];
    const corners = part.index ? part.index.length : ids.length;
    for (let c = 0; c < corners; c++) triangles[k++] = ids[part.index ? part.index[c] : c];
  });
  return { positions: Float64Array.from(coordinates), vertexCount, triangles, vertexIds };
}

// Edge keys are low * vertexCount + high, exact in a double up to this many vertices.
const MAX_VERTICES = Math.floor(Math.sqrt(Number.MAX_SAFE_INTEGER));

/**
 * The mesh's undirected edges by their number of triangles.
 * @returns { edges, degenerateTriangles, boundary: Uint32Array of vertex pairs (one triangle),
 *   nonManifold: Uint32Array of vertex pairs (more than two triangles) }
 */
export function classifyEdges(triangles, vertexCount) {
  if (vertexCount > MAX_VERTICES) throw new Error(`${vertexCount} vertices: too many for the edge analysis`);
  const keys = new Float64Array(triangles.length);
  let n = 0;
  let degenerateTriangles = 0;
  const key = (a, b) => (a < b ? a * vertexCount + b : b * vertexCount + a);
  for (let t = 0; t < triangles.length; t += 3) {
    const a = triangles[t];
    const b = triangles[t + 1];
    const c = triangles[t + 2];
    if (a === b || b === c || a === c) {
      degenerateTriangles++;
      continue;
    }
    keys[n++] = key(a, b);
    keys[n++] = key(b, c);
    keys[n++] = key(c, a);
  }
  const sorted = keys.subarray(0, n).sort();
  const boundary = [];
  const nonManifold = [];
  let edges = 0;
  for (let i = 0; i < n; ) {
    let j = i + 1;
    while (j < n && sorted[j] === sorted[i]) j++;
    edges++;
    if (j - i === 1 || j - i > 2) {
      const low = Math.floor(sorted[i] / vertexCount);
      (j - i === 1 ? boundary : nonManifold).push(low, sorted[i] - low * vertexCount);
    }
    i = j;
  }
  return { edges, degenerateTriangles, boundary: Uint32Array.from(boundary), nonManifold: Uint32Array.from(nonManifold) };
}

/**
 * The boundary loops: components of the boundary-edge graph, largest first.
 * @returns [{ edges: number of boundary edges, vertices: Uint32Array of its vertex ids }]
 */
export function boundaryLoops(boundary, vertexCount) {
  const parent = new Int32Array(vertexCount).fill(-1);
  const find = (v) => {
    let root = v;
    while (parent[root] !== root) root = parent[root];
    while (parent[v] !== root) [v, parent[v]] = [parent[v], root];
    return root;
  };
  for (const v of boundary) if (parent[v] === -1) parent[v] = v;
  for (let i = 0; i < boundary.length; i += 2) {
    const a = find(boundary[i]);
    const b = find(boundary[i + 1]);
    if (a !== b) parent[a] = b;
  }
  const loops = new Map();  // root -> { edges, vertices }
  const loopOf = (v) => {
    const root = find(v);
    if (!loops.has(root)) loops.set(root, { edges: 0, vertices: new Set() });
    return loops.get(root);
  };
  for (let i = 0; i < boundary.length; i += 2) {
    const loop = loopOf(boundary[i]);
    loop.edges++;
    loop.vertices.add(boundary[i]).add(boundary[i + 1]);
  }
  return [...loops.values()]
    .map((loop) => ({ edges: loop.edges, vertices: Uint32Array.from(loop.vertices) }))
    .sort((a, b) => b.edges - a.edges);
}

/** Weld, classify the edges, trace the loops: everything the viewer draws and lists. */
export function analyseMesh(parts, step) {
  const mesh = weldParts(parts, step);
  const edges = classifyEdges(mesh.triangles, mesh.vertexCount);
  const loops = boundaryLoops(edges.boundary, mesh.vertexCount);
  return { mesh, edges, loops };
}
