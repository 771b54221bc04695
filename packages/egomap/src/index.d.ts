// Types of the egomap npm package entry (src/index.js). The classes are those of the WebAssembly
// wrapper (egomap.d.ts, documented in docs/api-js.md).
import type { CreateEgomapOptions, Egomap } from './egomap.js';

export { Asset, Character, Clip, Egomap, Retargeter, decodeCompressedGlb, usesCompression } from './egomap.js';
export type {
  BuildCharacterOptions, ClipInfo, ContactMetrics, CreateEgomapOptions, CreateRetargeterOptions,
  ExportedFiles, ExportOptions, OutputFormat, RetargetDebug, RetargetFile, RetargetMode,
  RetargetOptionInfo, RetargetOptions, RigArrays, SurfaceDebug, WriteGlbOptions,
} from './egomap.js';

/** The package version (the project version of the top CMakeLists.txt). */
export const version: string;

/**
 * Loads the WebAssembly module. Browser: fetches `egomap_simd.wasm` (SIMD128 engines) or
 * `egomap.wasm` next to the package module unless `wasmUrl` or `wasmBinary` is given. Node: reads
 * it from the package folder.
 */
export function createEgomap(options?: CreateEgomapOptions): Promise<Egomap>;
