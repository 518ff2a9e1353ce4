// three.js's DRACOLoader with its decoder taken from the bundle: DRACOLoader normally fetches
// draco_wasm_wrapper.js and draco_decoder.wasm by URL before it starts its (Blob URL) workers;
// here build.mjs bundles both files and _loadLibrary hands them over, so decoding works from
// file:// without any request. One loader (and one pool of workers) serves the whole page.
import { DRACOLoader } from 'three/addons/loaders/DRACOLoader.js';
import wasmWrapper from 'draco-decoder:draco_wasm_wrapper.js';
import wasmBinary from 'draco-decoder:draco_decoder.wasm';

class EmbeddedDracoLoader extends DRACOLoader {
  _loadLibrary(url, responseType) {
    if (responseType === 'text' && String(url).endsWith('draco_wasm_wrapper.js')) return Promise.resolve(wasmWrapper);
    if (responseType === 'arraybuffer' && String(url).endsWith('draco_decoder.wasm')) {
      return Promise.resolve(wasmBinary.slice().buffer);
    }
    return Promise.reject(new Error(`Draco decoder file ${url} is not in the report (WebAssembly is required)`));
  }
}

let shared = null;

/** The page's DRACOLoader. */
export function dracoLoader() {
  if (!shared) {
    shared = new EmbeddedDracoLoader();
    shared.setWorkerLimit(Math.max(1, Math.min(4, navigator.hardwareConcurrency || 2)));
  }
  return shared;
}

/** Decodes a .drc file into a BufferGeometry (positions, and normals when the file has them). */
export function decodeDraco(bytes) {
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  return new Promise((resolve, reject) => dracoLoader().parse(buffer, resolve, reject));
}
