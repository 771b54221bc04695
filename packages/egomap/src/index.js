// The egomap npm package entry: the WebAssembly API of wasm/egomap.js (copied next to this file as
// dist/egomap.js) with the browser .wasm located relative to this module, so bundlers (Vite,
// webpack 5, esbuild with a file loader) find and copy it. Types in index.d.ts.
import { createEgomap as createEgomapWithOptions } from './egomap.js';

export { Asset, Character, Clip, Egomap, Retargeter, decodeCompressedGlb, usesCompression } from './egomap.js';
export { version } from './version.js';

const IS_NODE =
  typeof process !== 'undefined' && !!(process.versions && process.versions.node) &&
  typeof window === 'undefined';

/**
 * Loads the WebAssembly module. In a browser the .wasm is fetched from next to this module
 * (`new URL('./egomap.wasm', import.meta.url)`) unless options.wasmUrl / wasmBinary say otherwise;
 * in Node it is read from the package folder.
 */
export async function createEgomap(options = {}) {
  if (!IS_NODE && !options.moduleFactory && !options.wasmUrl && !options.wasmBinary) {
    options = { ...options, wasmUrl: new URL('./egomap.wasm', import.meta.url).href };
  }
  return createEgomapWithOptions(options);
}
