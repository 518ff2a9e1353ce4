// The viewer's edge analysis (src/viewer/mesh_edges.js) on small meshes with known counts,
// in Node without a browser:  node tests/browser/mesh_edges_test.mjs
import assert from 'node:assert/strict';
import { analyseMesh } from '../../src/viewer/mesh_edges.js';

const part = (positions, index, matrix = null) => ({ positions: Float32Array.from(positions), index: index && Uint32Array.from(index), matrix });
const counts = ({ mesh, edges, loops }) => ({
  vertices: mesh.vertexCount, edges: edges.edges, boundary: edges.boundary.length / 2,
  nonManifold: edges.nonManifold.length / 2, degenerate: edges.degenerateTriangles, holes: loops.map((l) => l.edges),
});
const cases = [];
const test = (name, run) => cases.push([name, run]);

test('two triangles: one loop of four', () => {
  const quad = part([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0], [0, 1, 2, 0, 2, 3]);
  assert.deepEqual(counts(analyseMesh([quad], 0)), { vertices: 4, edges: 5, boundary: 4, nonManifold: 0, degenerate: 0, holes: [4] });
});

test('a vertex split by the decoder is welded by position', () => {
  const split = part([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 0, 1, 0], [0, 1, 2, 3, 2, 4]);
  assert.deepEqual(counts(analyseMesh([split], 0)).boundary, 4);
  assert.deepEqual(counts(analyseMesh([split], null)).boundary, 6);  // without welding: two triangles apart
});

test('three triangles on one edge: non-manifold', () => {
  const fan = part([0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1], [0, 1, 2, 1, 0, 3, 0, 1, 4]);
  assert.deepEqual(counts(analyseMesh([fan], 0)), { vertices: 5, edges: 7, boundary: 6, nonManifold: 1, degenerate: 0, holes: [6] });
});

test('degenerate triangles add no edge; loops touching at a vertex are one', () => {
  const bowtie = part([0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0], [0, 1, 2, 0, 3, 4, 0, 0, 1]);
  assert.deepEqual(counts(analyseMesh([bowtie], 0)), { vertices: 5, edges: 6, boundary: 6, nonManifold: 0, degenerate: 1, holes: [6] });
});

test('tiles weld on the quantization grid after their matrices', () => {
  const step = 0.25;
  // Two triangles in grid units, scaled by the step; the second moved by (about) 4 steps
  // along x and turned by a rounding error, as a tile transform times a glTF node can be.
  const a = [0, 0, 0, 4, 0, 0, 4, 4, 0];
  const b = [0, 0, 0, 4, 4, 0, 0, 4, 0];
  const tile = (dx, e = 0) => ({ elements: [step, e, 0, 0, -e, step, 0, 0, 0, 0, step, 0, dx, 0, 0, 1] });
  const tiles = (dx, e) => [part(a, [0, 1, 2], tile(0)), part(b, [0, 1, 2], tile(dx, e))];
  assert.deepEqual(counts(analyseMesh(tiles(0), step)).holes, [4]);  // a square of two triangles
  const moved = counts(analyseMesh(tiles(1.0000000001, 1e-17), step));
  assert.deepEqual([moved.vertices, moved.boundary, moved.holes], [4, 4, [4]]);  // a parallelogram
  assert.equal(counts(analyseMesh(tiles(1.0000000001, 1e-17), 0)).vertices, 6);  // exact positions differ
});

test('holes are listed largest first', () => {
  // A square annulus of 8 triangles: an outer loop of 4 edges and an inner loop of 4.
  const p = [0, 0, 0, 3, 0, 0, 3, 3, 0, 0, 3, 0, 1, 1, 0, 2, 1, 0, 2, 2, 0, 1, 2, 0];
  const t = [0, 1, 5, 0, 5, 4, 1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7];
  // One more triangle outside edge 3-0: the outer loop grows to 5 edges.
  assert.deepEqual(counts(analyseMesh([part([...p, -1, 1.5, 0], [...t, 3, 8, 0])], 0)).holes, [5, 4]);
});

let failed = 0;
for (const [name, run] of cases) {
  try {
    run();
    console.log(`ok   ${name}`);
  } catch (error) {
    failed++;
    console.log(`FAIL ${name}\n${error.message}`);
  }
}
console.log(failed ? `${failed} of ${cases.length} failed` : `all ${cases.length} passed`);
process.exit(failed ? 1 : 0);
