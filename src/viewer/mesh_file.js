// One embedded mesh file (.drc through DRACOLoader, .ply through PLYLoader) as a three.js mesh
// and the part list the edge analysis welds.
import { Box3, BufferAttribute, Matrix4, Mesh, Vector3 } from 'three';
import { PLYLoader } from 'three/addons/loaders/PLYLoader.js';
import { decodeDraco } from './draco_loader.js';

/**
 * @param bytes the file's bytes
 * @param file its FILES_JSON entry: format "drc" or "ply"; an optional origin [x, y, z] is added
 *   to every position (a .drc whose positions crust stored relative to an offset)
 * @returns { object, parts, step }: step 0 welds a .drc's points by exact position (the decoder
 *   may split vertices), null keeps a .ply's own vertices (as crust inspect reads them)
 */
export async function loadMeshFile(bytes, file, material) {
  let geometry;
  if (file.format === 'drc') {
    geometry = await decodeDraco(bytes);
  } else if (file.format === 'ply') {
    geometry = new PLYLoader().parse(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength));
  } else {
    throw new Error(`${file.name}: cannot show a mesh of format "${file.format}" (drc or ply)`);
  }
  const mesh = new Mesh(geometry, material);
  let matrix = null;
  if (Array.isArray(file.origin) && file.origin.length === 3) {
    matrix = new Matrix4().makeTranslation(file.origin[0], file.origin[1], file.origin[2]);
    mesh.position.fromArray(file.origin);
  }
  const positions = float32Attributes(geometry, mesh);
  const part = { geometry, positions, index: geometry.index?.array ?? null, matrix };
  return { object: mesh, parts: [part], step: file.format === 'ply' ? null : 0 };
}

/**
 * WebGL takes no float64 attributes, which PLYLoader makes of a PLY's double properties. Such
 * positions are drawn as float32 offsets from their centre (the mesh moved there) and kept in
 * double for the edge analysis; other float64 attributes are simply converted.
 * @returns the positions to weld (the original array)
 */
function float32Attributes(geometry, mesh) {
  const position = geometry.getAttribute('position');
  for (const [name, attribute] of Object.entries(geometry.attributes)) {
    if (name !== 'position' && attribute.array instanceof Float64Array) {
      geometry.setAttribute(name, new BufferAttribute(Float32Array.from(attribute.array), attribute.itemSize, attribute.normalized));
    }
  }
  if (!(position.array instanceof Float64Array)) return position.array;
  const centre = new Box3().setFromBufferAttribute(position).getCenter(new Vector3());
  const local = new Float32Array(position.array.length);
  for (let i = 0; i < local.length; i++) local[i] = position.array[i] - centre.getComponent(i % 3);
  geometry.setAttribute('position', new BufferAttribute(local, 3));
  mesh.position.add(centre);
  return position.array;
}
