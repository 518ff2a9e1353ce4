// The 3D view of one item: a three.js scene drawn into the viewer's own 2D canvas through the
// page's shared WebGL renderer, OrbitControls, lights that follow the camera, a toolbar of
// toggles, and rendering on demand (after a camera move, a toggle, or a tile that arrived).
import {
  AmbientLight, Box3, BufferAttribute, BufferGeometry, Color, DirectionalLight, DoubleSide, Group, LineBasicMaterial,
  LineSegments, MeshStandardMaterial, PerspectiveCamera, Points, PointsMaterial, Scene, Sphere, Vector3,
} from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { h } from './dom.js';
import { renderInto } from './shared_renderer.js';

export const COLOURS = { surface: 0xc9ced6, boundary: 0xe4572e, nonManifold: 0xd62dd6, selected: 0xffc400, points: 0x1f6fd1 };

export class MeshViewer {
  constructor() {
    this.canvas = h('canvas', { class: 'viewer-canvas' });
    this.toolbar = h('div', { class: 'viewer-toolbar' });
    this.status = h('div', { class: 'viewer-status' }, 'loading…');
    this.side = h('div', { class: 'viewer-side' });
    this.element = h('div', { class: 'viewer' }, this.toolbar, this.status,
      h('div', { class: 'viewer-body' }, h('div', { class: 'viewer-frame' }, this.canvas), this.side));

    this.scene = new Scene();
    this.scene.background = new Color(0xf4f5f7);
    this.content = new Group();  // the mesh's own frame; turned when z is up
    this.scene.add(this.content);
    this.camera = new PerspectiveCamera(40, 1.6, 0.01, 100);
    const light = new DirectionalLight(0xffffff, 2.6);
    light.position.set(0.3, 0.6, 1);
    this.camera.add(light);
    this.scene.add(this.camera, new AmbientLight(0xffffff, 0.55));
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.addEventListener('change', () => this.requestRender());

    // The surface's material; faces are pushed back a little so the edges drawn on them show.
    this.material = new MeshStandardMaterial({
      color: COLOURS.surface, roughness: 0.85, metalness: 0, side: DoubleSide,
      polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,
    });
    this.beforeRender = [];  // called before each frame (the tiles renderer's update)
    this.afterRender = [];  // resolved after the next frame
    this.frameRequested = false;
    this.flight = null;
    this.bounds = new Sphere(new Vector3(), 1);
    new ResizeObserver(() => this.resize()).observe(this.canvas);
  }

  resize() {
    const ratio = window.devicePixelRatio || 1;
    const width = Math.max(1, Math.round(this.canvas.clientWidth * ratio));
    const height = Math.max(1, Math.round(this.canvas.clientHeight * ratio));
    if (width === this.canvas.width && height === this.canvas.height) return;
    this.canvas.width = width;
    this.canvas.height = height;
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.onResize?.(width, height);
    this.requestRender();
  }

  requestRender() {
    if (this.frameRequested) return;
    this.frameRequested = true;
    requestAnimationFrame((time) => this.frame(time));
  }

  /** A promise resolved once the scene has been drawn (after the next frame). */
  rendered() {
    return new Promise((resolve) => {
      this.afterRender.push(resolve);
      this.requestRender();
    });
  }

  frame(time) {
    this.frameRequested = false;
    if (this.flight) this.fly(time);
    this.camera.updateMatrixWorld();
    for (const hook of this.beforeRender) hook();
    renderInto(this.canvas, this.scene, this.camera);
    for (const resolve of this.afterRender.splice(0)) resolve();
  }

  /** Looks at `sphere` (in the content frame) from the current direction. */
  frameSphere(sphere) {
    this.bounds.copy(sphere);
    if (!(this.bounds.radius > 0)) this.bounds.radius = 1;
    const centre = this.content.localToWorld(this.bounds.center.clone());
    const distance = (0.85 * this.bounds.radius) / Math.sin((this.camera.fov * Math.PI) / 360);
    const direction = new Vector3(0.35, 0.25, 1).normalize();
    this.camera.near = this.bounds.radius / 1000;
    this.camera.far = this.bounds.radius * 100;
    this.camera.position.copy(centre).addScaledVector(direction, distance);
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(centre);
    this.controls.update();
    this.requestRender();
  }

  /** Moves the camera, in half a second, to look at a point (content frame) from `distance`. */
  flyTo(point, distance) {
    const target = this.content.localToWorld(point.clone());
    const direction = this.camera.position.clone().sub(this.controls.target).normalize();
    this.flight = {
      start: null,
      fromPosition: this.camera.position.clone(), fromTarget: this.controls.target.clone(),
      toPosition: target.clone().addScaledVector(direction, distance), toTarget: target,
    };
    this.requestRender();
  }

  fly(time) {
    const f = this.flight;
    f.start ??= time;
    const t = Math.min(1, (time - f.start) / 500);
    const s = t * t * (3 - 2 * t);
    this.camera.position.lerpVectors(f.fromPosition, f.toPosition, s);
    this.controls.target.lerpVectors(f.fromTarget, f.toTarget, s);
    this.controls.update();
    if (t < 1) this.requestRender();
    else this.flight = null;
  }

  /** z up (scans, terrain) or y up (three.js's and most meshes' convention). */
  setZUp(zUp) {
    this.content.rotation.x = zUp ? -Math.PI / 2 : 0;
    this.content.updateMatrixWorld(true);
    this.frameSphere(this.bounds);
  }

  setFlatShading(flat) {
    this.material.flatShading = flat;
    this.material.needsUpdate = true;
    this.requestRender();
  }

  /** A toolbar button that toggles between on and off. */
  addToggle(text, on, onChange) {
    const button = h('button', { type: 'button', class: 'toggle', 'aria-pressed': String(on) }, text);
    button.addEventListener('click', () => {
      on = !on;
      button.setAttribute('aria-pressed', String(on));
      onChange(on);
      this.requestRender();
    });
    this.toolbar.append(button);
    return button;
  }

  addButton(text, onClick) {
    const button = h('button', { type: 'button' }, text);
    button.addEventListener('click', onClick);
    this.toolbar.append(button);
    return button;
  }
}

/** A bounding sphere of flat x, y, z coordinates. */
export function sphereOf(positions) {
  const box = new Box3();
  const v = new Vector3();
  for (let i = 0; i < positions.length; i += 3) box.expandByPoint(v.fromArray(positions, i));
  return box.getBoundingSphere(new Sphere());
}

/**
 * Line segments between vertex pairs of `positions` (content frame, double precision), stored
 * relative to their centre so that float32 keeps their precision far from the origin.
 */
export function segments(positions, pairs, colour, centre) {
  const local = new Float32Array(3 * pairs.length);
  for (let i = 0; i < pairs.length; i++) {
    for (let k = 0; k < 3; k++) local[3 * i + k] = positions[3 * pairs[i] + k] - centre.getComponent(k);
  }
  const geometry = new BufferGeometry();
  geometry.setAttribute('position', new BufferAttribute(local, 3));
  const lines = new LineSegments(geometry, new LineBasicMaterial({ color: colour }));
  lines.position.copy(centre);
  return lines;
}

/** The input points (float32 x, y, z, content frame, relative to the object's position) as dots of a few pixels. */
export function pointCloud(xyz) {
  const geometry = new BufferGeometry();
  geometry.setAttribute('position', new BufferAttribute(xyz, 3));
  return new Points(geometry, new PointsMaterial({ color: COLOURS.points, size: 2, sizeAttenuation: false }));
}
