// A crust tileset (3D Tiles 1.1: tileset.json, tiles/NNNN.glb with KHR_draco_mesh_compression)
// through 3d-tiles-renderer's TilesRenderer, its files served from the report, every tile drawn
// with the viewer's material. Resolves once every tile with content is loaded, with the tiles'
// meshes as parts in the tileset's frame (each tile's transform and glTF node applied), to be
// welded on the tileset's quantization grid (extras.crust.position_step).
import { Matrix4, Sphere } from 'three';
import { TilesRenderer } from '3d-tiles-renderer';
import { GLTFExtensionsPlugin } from '3d-tiles-renderer/plugins';
import { dracoLoader } from './draco_loader.js';
import { EmbeddedFilesPlugin, embeddedUrl } from './embedded_files.js';

/** Tiles with content in a tileset.json (children included). */
function countContentTiles(node) {
  if (!node) return 0;
  const own = node.content?.uri || node.content?.url ? 1 : 0;
  return own + (node.children ?? []).reduce((sum, child) => sum + countContentTiles(child), 0);
}

/** The matrix from `object` to the frame of its tile's scene (the tile transform included). */
function matrixInTileset(object, tileScene) {
  const matrix = new Matrix4();
  for (let o = object; o; o = o.parent) {
    matrix.premultiply(o.matrix);
    if (o === tileScene) break;
  }
  return matrix;
}

/** A plain float32 x, y, z array of a position attribute (interleaved or normalized ones copied). */
function positionArray(attribute) {
  if (attribute.isInterleavedBufferAttribute !== true && !attribute.normalized && attribute.array instanceof Float32Array) {
    return attribute.array;
  }
  const out = new Float32Array(3 * attribute.count);
  for (let i = 0; i < attribute.count; i++) out.set([attribute.getX(i), attribute.getY(i), attribute.getZ(i)], 3 * i);
  return out;
}

/**
 * @param files the report's EmbeddedFiles; `tilesetFile` the item's "tileset" entry
 * @param viewer the MeshViewer to load into (its camera drives which tiles load)
 * @returns Promise<{ object, parts, step, tiles }>
 */
export function loadTileset(files, item, tilesetFile, viewer) {
  const json = JSON.parse(new TextDecoder().decode(files.bytes(tilesetFile)));
  const expected = countContentTiles(json.root);
  const step = Number(json.extras?.crust?.position_step) > 0 ? Number(json.extras.crust.position_step) : 0;

  const tiles = new TilesRenderer(embeddedUrl(item, tilesetFile.name));
  tiles.registerPlugin(new EmbeddedFilesPlugin(files));
  tiles.registerPlugin(new GLTFExtensionsPlugin({ dracoLoader: dracoLoader(), autoDispose: false }));
  tiles.errorTarget = 0;  // crust's tiles are all leaves of one level: load every one in view
  tiles.displayActiveTiles = true;  // keep tiles outside the view in the scene
  tiles.setCamera(viewer.camera);
  tiles.setResolution(viewer.camera, viewer.canvas.width || 800, viewer.canvas.height || 500);
  viewer.onResize = (width, height) => tiles.setResolution(viewer.camera, width, height);
  viewer.content.add(tiles.group);
  viewer.beforeRender.push(() => tiles.update());
  tiles.addEventListener('needs-update', () => viewer.requestRender());

  return new Promise((resolve, reject) => {
    if (expected === 0) reject(new Error(`${tilesetFile.name}: the tileset has no tile with content`));
    let loaded = 0;
    tiles.addEventListener('load-root-tileset', () => {
      const sphere = new Sphere();
      if (tiles.getBoundingSphere(sphere)) viewer.frameSphere(sphere);
    });
    tiles.addEventListener('load-error', (event) => {
      reject(new Error(`${event.url ?? tilesetFile.name}: ${event.error?.message ?? event.error}`));
    });
    tiles.addEventListener('load-model', (event) => {
      event.scene.traverse((o) => {
        if (!o.isMesh) return;
        o.material.dispose?.();
        o.material = viewer.material;
      });
      loaded++;
      if (loaded === expected) resolve({ object: tiles.group, parts: tileParts(tiles), step, tiles });
    });
    viewer.requestRender();
  });
}

/** Every loaded tile mesh, with its matrix into the tileset's frame. */
function tileParts(tiles) {
  const parts = [];
  tiles.forEachLoadedModel((scene) => {
    scene.updateMatrixWorld(true);
    scene.traverse((o) => {
      if (!o.isMesh) return;
      const geometry = o.geometry;
      parts.push({ geometry, positions: positionArray(geometry.getAttribute('position')), index: geometry.index?.array ?? null, matrix: matrixInTileset(o, scene) });
    });
  });
  return parts;
}
