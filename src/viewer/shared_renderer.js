// One WebGL context for every viewer of the page. A browser keeps only about 16 WebGL contexts
// alive and a batch report may have more viewers than that, so each viewer draws into a plain
// 2D canvas: its scene is rendered here, in the lower-left corner of one hidden WebGL canvas,
// and copied over at once.
import { Vector2, WebGLRenderer } from 'three';

let renderer = null;
const size = new Vector2();

export function sharedRenderer() {
  if (!renderer) {
    renderer = new WebGLRenderer({ antialias: true });
    renderer.setPixelRatio(1);  // the viewers' canvases already count device pixels
    renderer.setScissorTest(true);
  }
  return renderer;
}

/** Renders `scene` through `camera` into the 2D canvas `target` (its full size, in pixels). */
export function renderInto(target, scene, camera) {
  const r = sharedRenderer();
  const { width, height } = target;
  if (width === 0 || height === 0) return;
  r.getSize(size);
  if (size.x < width || size.y < height) r.setSize(Math.max(size.x, width), Math.max(size.y, height), false);
  const canvasHeight = r.domElement.height;
  r.setViewport(0, 0, width, height);
  r.setScissor(0, 0, width, height);
  r.render(scene, camera);
  const context = target.getContext('2d');
  context.clearRect(0, 0, width, height);
  context.drawImage(r.domElement, 0, canvasHeight - height, width, height, 0, 0, width, height);
}
