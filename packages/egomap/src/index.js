// The egomap npm package entry: the WebAssembly API of wasm/egomap.js (copied next to this file as
// dist/egomap.js) with the browser .wasm located relative to this module, so bundlers (Vite,
// webpack 5, esbuild with a file loader) find and copy it. Types in index.d.ts.
import { createEgomap as createEgomapWithOptions, wasmSimdSupported } from './egomap.js';

export { Asset, Character, Clip, Egomap, Retargeter, decodeCompressedGlb, usesCompression } from './egomap.js';
export { version } from './version.js';

const IS_NODE =
  typeof process !== 'undefined' && !!(process.versions && process.versions.node) &&
  typeof window === 'undefined';

/**
 * Loads the WebAssembly module. In a browser the .wasm is fetched from next to this module, the
 * SIMD128 build (`egomap_simd.wasm`) where the engine runs SIMD and options.simd is not false,
 * else the plain one (`egomap.wasm`), unless options.wasmUrl / wasmBinary say otherwise; in Node
 * both are read from the package folder and picked the same way.
 */
export async function createEgomap(options = {}) {
  if (!IS_NODE && !options.moduleFactory && !options.wasmUrl && !options.wasmBinary) {
    const wanted = options.simd ?? 'auto';
    const simd = wanted === 'auto' ? wasmSimdSupported() : !!wanted;
    // Two literal new URL(...) so that bundlers find and copy both files.
    const wasmUrl = simd ? new URL('./egomap_simd.wasm', import.meta.url).href
      : new URL('./egomap.wasm', import.meta.url).href;
    options = { ...options, simd, wasmUrl };
  }
  return createEgomapWithOptions(options);
}
