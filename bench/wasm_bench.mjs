// Benchmark of the WebAssembly retargeter in Node: ms per frame for 1, 10 and 50 characters
// retargeted from the same source frame (each character its own Retargeter).
// Usage: node bench/wasm_bench.mjs [--frames N] [--debug] [--mode egocentric|baseline]
//   (EGOMAP_WASM_DIST selects the build, default build/wasm/dist). Prints a table and JSON.
import { existsSync, readFileSync } from 'node:fs';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const args = process.argv.slice(2);
const option = (name, fallback) => {
  const i = args.indexOf(`--${name}`);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : fallback;
};
const frames = Number(option('frames', 120));
const debug = args.includes('--debug');
const mode = option('mode', 'egocentric');
const dist = resolve(root, process.env.EGOMAP_WASM_DIST || 'build/wasm/dist');
const { createEgomap } = await import(pathToFileURL(join(dist, 'egomap.js')).href);
const egomap = await createEgomap();
const bytes = (p) => new Uint8Array(readFileSync(p));

// Shipped performer + its first motion + child; else the Khronos figures of ../shared.
const assets = join(root, 'assets');
const shared = join(root, '..', 'shared', 'data', 'characters');
let sourcePath = join(assets, 'characters', 'performer.glb');
let targetPath = join(assets, 'characters', 'child.glb');
const motionsDir = join(assets, 'motions');
let motionPath = null;
if (existsSync(motionsDir)) {
  const { readdirSync } = await import('node:fs');
  const glbs = readdirSync(motionsDir).filter((n) => n.endsWith('.glb')).sort();
  if (glbs.length) motionPath = join(motionsDir, glbs[0]);
}
if (!existsSync(sourcePath) || !motionPath) {
  sourcePath = join(shared, 'khronos_RiggedFigure.glb');
  targetPath = join(shared, 'stamenov_girl.glb');
  motionPath = null;
}
const sourceAsset = egomap.loadAsset(bytes(sourcePath), '', sourcePath);
const targetAsset = egomap.loadAsset(bytes(targetPath), '', targetPath);
const source = egomap.buildCharacter(sourceAsset, { name: 'source' });
const target = egomap.buildCharacter(targetAsset, { name: 'target' });
let clip;
if (motionPath) {
  const motion = egomap.loadAsset(bytes(motionPath), '', motionPath);
  clip = egomap.remapClip(motion, 0, source);
  motion.delete();
} else {
  clip = sourceAsset.clip(0);
}

// Global warm-up so V8 tiers the wasm up (Liftoff -> TurboFan) before anything is measured.
{
  const r = egomap.createRetargeter(source, target, { mode, debug });
  for (let f = 0; f < 400; f++) {
    r.sampleClip(clip, (f % clip.frameCount) / clip.frameRate);
    r.retarget();
  }
  r.delete();
}

const results = [];
for (const count of [1, 10, 50]) {
  const retargeters = Array.from({ length: count },
    () => egomap.createRetargeter(source, target, { mode, debug }));
  // Warm-up: about 500 retargets whatever the count, so the engine has tiered the wasm code up
  // before timing (with 5 frames, 1 character was timed mostly in the baseline compiler).
  for (let f = 0; f < Math.max(5, Math.ceil(500 / count)); f++) {
    for (const r of retargeters) {
      r.sampleClip(clip, f / clip.frameRate);
      r.retarget();
    }
  }
  const start = process.hrtime.bigint();
  for (let f = 0; f < frames; f++) {
    const t = (f % clip.frameCount) / clip.frameRate;
    // The page's pattern: every character samples the source frame and retargets it.
    for (const r of retargeters) {
      r.sampleClip(clip, t);
      r.retarget();
    }
  }
  const ms = Number(process.hrtime.bigint() - start) / 1e6;
  // Memory after the run: the wasm heap and Node's JS heap (docs/RESULTS.md).
  results.push({ characters: count, msPerFrame: ms / frames,
    msPerCharacterFrame: ms / frames / count,
    wasmMemoryMiB: egomap.module.HEAPF32.buffer.byteLength / (1024 * 1024),
    jsHeapMiB: process.memoryUsage().heapUsed / (1024 * 1024) });
  for (const r of retargeters) r.delete();
}
console.log(`egomap wasm bench: ${sourcePath.replace(root + '/', '')} -> ` +
  `${targetPath.replace(root + '/', '')}, ${frames} frames, mode ${mode}, debug ${debug}`);
console.log('characters  ms/frame  ms/character/frame');
for (const r of results) {
  console.log(`${String(r.characters).padStart(10)}  ${r.msPerFrame.toFixed(3).padStart(8)}  ` +
    `${r.msPerCharacterFrame.toFixed(4).padStart(18)}`);
}
console.log(JSON.stringify({ mode, debug, frames, results }));
clip.delete();
source.delete();
target.delete();
sourceAsset.delete();
targetAsset.delete();
