// The 3D viewer section of one item: loads its mesh or tileset, draws the boundary and
// non-manifold edges, lists the largest holes (click: fly there), offers the shading, edges,
// input points and up-axis toggles, and reports what it shows for the tests.
import { Vector3 } from 'three';
import { h, formatNumber } from './dom.js';
import { COLOURS, MeshViewer, pointCloud, segments, sphereOf } from './mesh_viewer.js';
import { analyseMesh } from './mesh_edges.js';
import { applyWeldedNormals } from './mesh_normals.js';
import { loadMeshFile } from './mesh_file.js';
import { loadTileset } from './tileset_viewer.js';
import { sharedRenderer } from './shared_renderer.js';

const HOLES_LISTED = 50;

/**
 * Adds the item's viewer to `container`.
 * @returns null when the item has no embedded mesh (a note says why), else a promise of
 *   { triangles, boundaryEdges, nonManifoldEdges, holes, vertices } once everything is drawn.
 */
export function itemViewer(container, files, index, item) {
  const meshFile = files.find(index, 'mesh');
  const tilesetFile = files.find(index, 'tileset');
  if (!meshFile && !tilesetFile) {
    const omitted = files.omittedFor(index).filter((o) => o.role === 'mesh' || o.role === 'tileset');
    const note = omitted.length > 0 ? `not embedded: ${omitted.map((o) => o.reason).join('; ')}`
      : item.status === 'ok' ? 'no mesh embedded in this report' : `no mesh (${item.status})`;
    container.append(h('p', { class: 'note' }, note));
    return null;
  }
  const viewer = new MeshViewer();
  container.append(viewer.element);
  return show(viewer, files, index, meshFile, tilesetFile).catch((error) => {
    // Draco's workers reject with a message object ({ error: text }), not an Error.
    const message = String(error?.message ?? error?.error ?? error);
    viewer.status.textContent = `cannot show the mesh: ${message}`;
    viewer.status.classList.add('error');
    console.error(`crust report, item ${index}: ${message}`);
    return { error: message };
  });
}

async function show(viewer, files, index, meshFile, tilesetFile) {
  try {
    sharedRenderer();
  } catch (error) {
    throw new Error(`WebGL is not available in this browser (${error.message})`);
  }
  let source;
  if (tilesetFile) {
    source = await loadTileset(files, index, tilesetFile, viewer);
  } else {
    source = await loadMeshFile(files.bytes(meshFile), meshFile, viewer.material);
    viewer.content.add(source.object);
  }
  const { mesh, edges, loops } = analyseMesh(source.parts, source.step);
  applyWeldedNormals(source.parts, mesh);
  const bounds = sphereOf(mesh.positions);
  if (!tilesetFile) viewer.frameSphere(bounds);

  const boundary = segments(mesh.positions, edges.boundary, COLOURS.boundary, bounds.center);
  const nonManifold = segments(mesh.positions, edges.nonManifold, COLOURS.nonManifold, bounds.center);
  viewer.content.add(boundary, nonManifold);

  viewer.addToggle('flat shading', false, (on) => viewer.setFlatShading(on));
  viewer.addToggle('edges', true, (on) => { boundary.visible = on; nonManifold.visible = on; });
  const pointsFile = files.find(index, 'points');
  if (pointsFile?.format === 'xyz32') {
    const bytes = files.bytes(pointsFile);
    const count = 3 * Math.floor(bytes.byteLength / 12);
    const aligned = bytes.byteOffset % 4 === 0 ? bytes : bytes.slice();
    const cloud = pointCloud(new Float32Array(aligned.buffer, aligned.byteOffset, count));
    if (pointsFile.origin) cloud.position.fromArray(pointsFile.origin);  // float32 relative to it
    cloud.visible = false;
    viewer.content.add(cloud);
    viewer.addToggle('input points', false, (on) => { cloud.visible = on; });
  }
  viewer.addToggle('z up', false, (on) => viewer.setZUp(on));
  viewer.addButton('reset view', () => viewer.frameSphere(bounds));

  const triangles = source.parts.reduce((sum, p) => sum + (p.index ? p.index.length : p.positions.length / 3) / 3, 0);
  viewer.status.replaceChildren(
    `${formatNumber(triangles)} triangles${source.tiles ? ` in ${source.parts.length} tiles` : ''} · `,
    h('span', { class: 'swatch boundary' }), `${formatNumber(edges.boundary.length / 2)} boundary edges · `,
    h('span', { class: 'swatch non-manifold' }), `${formatNumber(edges.nonManifold.length / 2)} non-manifold edges · `,
    `${formatNumber(loops.length)} ${loops.length === 1 ? 'hole' : 'holes'}`,
    ...files.omittedFor(index).filter((o) => o.role === 'points').map((o) => ` · input points not embedded: ${o.reason}`),
  );
  viewer.side.append(holeList(viewer, mesh, loops, edges));

  await viewer.rendered();
  return {
    triangles,
    boundaryEdges: edges.boundary.length / 2,
    nonManifoldEdges: edges.nonManifold.length / 2,
    holes: loops.map((loop) => loop.edges),
    vertices: mesh.vertexCount,
  };
}

/** The largest boundary loops; clicking one flies the camera there and highlights it. */
function holeList(viewer, mesh, loops, edges) {
  const panel = h('div', { class: 'holes' }, h('h4', {}, loops.length === 0 ? 'no holes' : `holes (${formatNumber(loops.length)})`));
  if (loops.length === 0) return panel;
  let highlight = null;
  const list = h('ol', {});
  loops.slice(0, HOLES_LISTED).forEach((loop, n) => {
    const button = h('button', { type: 'button' }, `${formatNumber(loop.edges)} edges`);
    button.addEventListener('click', () => {
      const sphere = sphereOf(loopPositions(mesh, loop));
      if (highlight) viewer.content.remove(highlight);
      highlight = segments(mesh.positions, loopEdges(edges.boundary, loop), COLOURS.selected, sphere.center);
      viewer.content.add(highlight);
      list.querySelectorAll('button').forEach((b) => b.classList.toggle('selected', b === button));
      viewer.flyTo(new Vector3().copy(sphere.center), Math.max(4 * sphere.radius, viewer.bounds.radius / 20));
    });
    list.append(h('li', { value: n + 1 }, button));
  });
  panel.append(list);
  if (loops.length > HOLES_LISTED) panel.append(h('p', { class: 'note' }, `and ${formatNumber(loops.length - HOLES_LISTED)} smaller ones`));
  return panel;
}

function loopPositions(mesh, loop) {
  const out = new Float64Array(3 * loop.vertices.length);
  loop.vertices.forEach((v, i) => out.set(mesh.positions.subarray(3 * v, 3 * v + 3), 3 * i));
  return out;
}

/** The boundary edges (vertex pairs) of one loop. */
function loopEdges(boundary, loop) {
  const inLoop = new Set(loop.vertices);
  const pairs = [];
  for (let i = 0; i < boundary.length; i += 2) if (inLoop.has(boundary[i])) pairs.push(boundary[i], boundary[i + 1]);
  return pairs;
}
