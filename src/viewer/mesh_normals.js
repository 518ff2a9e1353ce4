// Smooth-shading normals from the welded mesh: area-weighted vertex normals computed once over
// all parts, so neither tile borders nor vertices split by the decoder show as creases.
import { BufferAttribute, Matrix3, Matrix4, Vector3 } from 'three';

/** Unit area-weighted normals, one per welded vertex (0, 0, 1 where no triangle has area). */
export function weldedNormals(mesh) {
  const { positions: p, triangles: t, vertexCount } = mesh;
  const sums = new Float64Array(3 * vertexCount);
  for (let i = 0; i < t.length; i += 3) {
    const a = 3 * t[i];
    const b = 3 * t[i + 1];
    const c = 3 * t[i + 2];
    const ux = p[b] - p[a], uy = p[b + 1] - p[a + 1], uz = p[b + 2] - p[a + 2];
    const vx = p[c] - p[a], vy = p[c + 1] - p[a + 1], vz = p[c + 2] - p[a + 2];
    const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    for (const v of [a, b, c]) {
      sums[v] += nx;
      sums[v + 1] += ny;
      sums[v + 2] += nz;
    }
  }
  const normals = new Float32Array(3 * vertexCount);
  for (let v = 0; v < 3 * vertexCount; v += 3) {
    const length = Math.hypot(sums[v], sums[v + 1], sums[v + 2]);
    if (length > 0) normals.set([sums[v] / length, sums[v + 1] / length, sums[v + 2] / length], v);
    else normals[v + 2] = 1;
  }
  return normals;
}

/**
 * Sets each part's geometry normals to the welded ones, turned back into the part's own frame.
 * @param parts the parts given to weldParts, each with its `geometry`
 */
export function applyWeldedNormals(parts, mesh) {
  const normals = weldedNormals(mesh);
  const n = new Vector3();
  parts.forEach((part, k) => {
    const ids = mesh.vertexIds[k];
    const toPart = new Matrix3();
    if (part.matrix) toPart.getNormalMatrix(new Matrix4().copy(part.matrix).invert());
    const local = new Float32Array(3 * ids.length);
    for (let i = 0; i < ids.length; i++) {
      n.fromArray(normals, 3 * ids[i]).applyMatrix3(toPart).normalize();
      n.toArray(local, 3 * i);
    }
    part.geometry.setAttribute('normal', new BufferAttribute(local, 3));
  });
}
