// The report's data: the run (<script id="crust-run">) and the files embedded in it
// (<script id="crust-files">, base64), decoded on first use. Embedded files have virtual URLs,
// crust-embedded://item-N/NAME, which a tileset's relative references resolve against;
// EmbeddedFilesPlugin serves them to 3d-tiles-renderer in place of fetch(), so nothing is
// read from disk or network.

/** The parsed JSON of a <script type="application/json"> block, or null when it is absent. */
export function readJsonBlock(id) {
  const element = document.getElementById(id);
  if (!element) return null;
  try {
    return JSON.parse(element.textContent);
  } catch (error) {
    throw new Error(`the report's ${id} block is not valid JSON: ${error.message}`);
  }
}

export function base64ToBytes(text) {
  if (typeof Uint8Array.fromBase64 === 'function') return Uint8Array.fromBase64(text);
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
  return bytes;
}

const SCHEME = 'crust-embedded:';

/** The virtual URL of an item's embedded file. */
export const embeddedUrl = (item, name) => `${SCHEME}//item-${item}/${name}`;

export class EmbeddedFiles {
  /** @param block the crust-files JSON: { files: [...], omitted: [...] } (either may be missing) */
  constructor(block) {
    this.files = Array.isArray(block?.files) ? block.files : [];
    this.omitted = Array.isArray(block?.omitted) ? block.omitted : [];
    this.decoded = new Map();
  }

  forItem(item) {
    return this.files.filter((file) => file.item === item);
  }

  find(item, role) {
    return this.files.find((file) => file.item === item && file.role === role) ?? null;
  }

  omittedFor(item) {
    return this.omitted.filter((entry) => entry.item === item);
  }

  /** The file's bytes (decoded once, then kept). */
  bytes(file) {
    if (!this.decoded.has(file)) this.decoded.set(file, base64ToBytes(file.base64 ?? ''));
    return this.decoded.get(file);
  }

  /** The file behind a crust-embedded:// URL, or null. */
  byUrl(url) {
    const match = /^crust-embedded:\/\/item-(\d+)\/(.*)$/.exec(String(url));
    if (!match) return null;
    const item = Number(match[1]);
    const name = decodeURIComponent(match[2].replace(/[?#].*$/, ''));
    return this.files.find((file) => file.item === item && file.name === name) ?? null;
  }
}

/**
 * A 3d-tiles-renderer plugin that answers the renderer's requests (tileset.json, the tiles)
 * from the embedded files instead of fetch().
 */
export class EmbeddedFilesPlugin {
  constructor(files) {
    this.name = 'CRUST_EMBEDDED_FILES';
    this.files = files;
  }

  fetchData(url) {
    const file = this.files.byUrl(url);
    if (!file) return Promise.reject(new Error(`${url}: this file is not embedded in the report`));
    return Promise.resolve(new Response(this.files.bytes(file)));
  }
}
