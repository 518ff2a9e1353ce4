// A check of a tileset of any size in the browser (issue 16; tests/browser/tileset_test.mjs):
// 3d-tiles-renderer's TilesRenderer loads the tileset from its URL and, tile by tile, a narrow
// camera looks at each tile's box until that tile is loaded (decoded by three's DRACOLoader
// through the renderer's glTF plugin), its triangles counted; tiles out of view are disposed
// by the renderer's cache, so the page never holds the whole mesh. Bundled by build.mjs as
// crust-tileset-check.js, which sets window.crustTilesetCheck(url) ->
// Promise<{ expectedTiles, loadedTiles, expectedFaces, triangles, peakCachedBytes,
// peakTilesInView, seconds }>.
import { Matrix4, PerspectiveCamera, Vector3 } from 'three';
import { TilesRenderer } from '3d-tiles-renderer';
import { GLTFExtensionsPlugin } from '3d-tiles-renderer/plugins';
import { dracoLoader } from './draco_loader.js';

const TILE_TIMEOUT_MS = 300_000;

function trianglesOf(scene) {
  let n = 0;
  scene.traverse((o) => {
    if (!o.isMesh) return;
    const g = o.geometry;
    n += (g.index ? g.index.count : g.getAttribute('position').count) / 3;
  });
  return n;
}

/** The centre and radius of a tile's box in the tileset's frame (its transform applied). */
function tileSphere(tile) {
  const b = tile.boundingVolume.box;
  const m = new Matrix4();
  if (tile.transform) m.fromArray(tile.transform);
  const centre = new Vector3(b[0], b[1], b[2]).applyMatrix4(m);
  const s = new Vector3().setFromMatrixScale(m);  // crust's tiles: a scale and a translation
  return { centre, radius: Math.hypot(b[3] * s.x, b[7] * s.y, b[11] * s.z) };
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

async function checkTileset(url) {
  const started = performance.now();
  const json = await (await fetch(url)).json();
  const children = json.root.children ?? [];
  const tiles = new TilesRenderer(url);
  tiles.registerPlugin(new GLTFExtensionsPlugin({ dracoLoader: dracoLoader(), autoDispose: true }));
  tiles.errorTarget = 0;
  tiles.displayActiveTiles = false;
  tiles.lruCache.minSize = 0;
  tiles.lruCache.maxSize = 32;  // the tiles whose boxes the thin view crosses: none refused
  // The cache also refuses tiles beyond 0.4 GB of geometry (its default maxBytesSize): 100M
  // triangles in tiles of 1M hold 24 MB each, so a view crossing 17 of them stalled. The
  // count bound above is the one that keeps the page small; bytes are tracked, not bounded.
  tiles.lruCache.minBytesSize = 0;
  tiles.lruCache.maxBytesSize = Infinity;
  let peakBytes = 0;
  let peakInView = 0;
  const camera = new PerspectiveCamera(1, 1, 1, 2);
  tiles.setCamera(camera);
  tiles.setResolution(camera, 64, 64);
  const loaded = new Map();  // content uri -> triangles
  let failure = null;
  tiles.addEventListener('load-model', (event) => loaded.set(event.tile.content?.uri, trianglesOf(event.scene)));
  tiles.addEventListener('load-error', (event) => { failure = new Error(`${event.url}: ${event.error?.message ?? event.error}`); });
  for (const child of children) {
    const uri = child.content?.uri;
    const { centre, radius } = tileSphere(child);
    const r = Math.max(radius, 1e-9);
    camera.position.copy(centre).add(new Vector3(0, 0, 0.01 * r));  // a thin cone down from the centre
    camera.near = 1e-4 * r;  // a depth range the frustum's planes survive in float
    camera.far = 10 * r;
    camera.updateProjectionMatrix();
    camera.lookAt(centre);
    camera.updateMatrixWorld(true);
    const until = performance.now() + TILE_TIMEOUT_MS;
    while (!loaded.has(uri)) {
      if (failure) throw failure;
      if (performance.now() > until) throw new Error(`${uri}: not loaded within ${TILE_TIMEOUT_MS / 1000} s`);
      tiles.update();
      // Tiles whose boxes cross the view are all in use: a cache smaller than them refuses the
      // rest silently, so it grows to what is in view (their boxes overlap: consecutive runs).
      tiles.lruCache.maxSize = Math.max(32, tiles.stats.inFrustum + 4);
      peakBytes = Math.max(peakBytes, tiles.lruCache.cachedBytes);
      peakInView = Math.max(peakInView, tiles.stats.inFrustum);
      await sleep(10);
    }
  }
  const expectedFaces = children.reduce((sum, c) => sum + (c.extras?.faces ?? 0), 0);
  const triangles = [...loaded.values()].reduce((a, b) => a + b, 0);
  tiles.dispose();
  return { expectedTiles: children.length, loadedTiles: loaded.size, expectedFaces, triangles,
           peakCachedBytes: peakBytes, peakTilesInView: peakInView, seconds: (performance.now() - started) / 1000 };
}

window.crustTilesetCheck = checkTileset;
