// The WASM benchmark of bench/wasm_bench.mjs in Debian's headless Chromium (playwright-core):
// ms per frame for 1, 10 and 50 characters retargeted from the same source frame (each its own
// Retargeter), with the wasm memory size and performance.memory's JS heap after each count.
// Usage: node bench/wasm_bench_browser.mjs [--frames N] [--mode egocentric|baseline]
//   (EGOMAP_WASM_DIST selects the build, default build/wasm/dist; CHROMIUM the browser binary).
// Prints one JSON line like wasm_bench.mjs's last line.
import { resolve } from 'node:path';
import { openBrowserSession, repoRoot as root } from '../tools/browser_session.mjs';

const args = process.argv.slice(2);
const option = (name, fallback) => {
  const i = args.indexOf(`--${name}`);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : fallback;
};
const frames = Number(option('frames', 120));
const mode = option('mode', 'egocentric');
const dist = resolve(root, process.env.EGOMAP_WASM_DIST || 'build/wasm/dist');

// web/serve.mjs serves the wasm build under /wasm/ and the shipped assets under /assets/.
const session = await openBrowserSession({ wasmDir: dist, profilePrefix: 'egomap-bench-chromium-',
  chromiumArgs: ['--enable-precise-memory-info', '--js-flags=--expose-gc'] });
try {
  const { baseUrl, context } = session;
  const page = await context.newPage();
  await page.goto(`${baseUrl}manifest.json`);
  const result = await page.evaluate(async ({ frames, mode }) => {
    const { createEgomap } = await import('/wasm/egomap.js');
    const egomap = await createEgomap();
    const bytes = async (url) => new Uint8Array(await (await fetch(url)).arrayBuffer());
    const sourceAsset = egomap.loadAsset(await bytes('/assets/characters/performer.glb'), '',
      'performer.glb');
    const targetAsset = egomap.loadAsset(await bytes('/assets/characters/child.glb'), '',
      'child.glb');
    const motion = egomap.loadAsset(await bytes('/assets/motions/arms_crossed.glb'), '',
      'arms_crossed.glb');
    const source = egomap.buildCharacter(sourceAsset, { name: 'source' });
    const target = egomap.buildCharacter(targetAsset, { name: 'target' });
    const clip = egomap.remapClip(motion, 0, source);
    const mib = (bytes) => bytes / (1024 * 1024);
    const results = [];
    for (const count of [1, 10, 50]) {
      const retargeters = Array.from({ length: count },
        () => egomap.createRetargeter(source, target, { mode }));
      // Warm-up: about 500 retargets whatever the count, so the wasm code is tiered up.
      for (let f = 0; f < Math.max(5, Math.ceil(500 / count)); f++) {
        for (const r of retargeters) {
          r.sampleClip(clip, f / clip.frameRate);
          r.retarget();
        }
      }
      const start = performance.now();
      for (let f = 0; f < frames; f++) {
        const t = (f % clip.frameCount) / clip.frameRate;
        for (const r of retargeters) {
          r.sampleClip(clip, t);
          r.retarget();
        }
      }
      const ms = performance.now() - start;
      results.push({ characters: count, msPerFrame: ms / frames,
        msPerCharacterFrame: ms / frames / count,
        wasmMemoryMiB: mib(egomap.module.HEAPF32.buffer.byteLength),
        jsHeapMiB: performance.memory ? mib(performance.memory.usedJSHeapSize) : undefined });
      for (const r of retargeters) r.delete();
    }
    clip.delete();
    source.delete();
    target.delete();
    motion.delete();
    sourceAsset.delete();
    targetAsset.delete();
    return { browser: navigator.userAgent, mode, frames, results };
  }, { frames, mode });
  console.log(JSON.stringify(result));
} finally {
  await session.close();
}
