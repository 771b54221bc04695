// The one-thread crowd: n retargeters on the main thread. Measures (1) a timed loop of crowd
// frames back to back, i.e. the frame rate the retargeting alone allows, and (2) the frames that
// requestAnimationFrame actually delivers in two seconds with the crowd retargeted in each.
// Sets window.result for bench/crowd_browser.mjs and tests/browser/crowd.test.mjs.
import { createEgomap } from '/wasm/egomap.js';
import { loadCrowdAssets, createCrowd, retargetCrowd } from '/web/crowd/crowd.js';

const params = new URLSearchParams(location.search);
const n = Number(params.get('n') || 200);
const frames = Number(params.get('frames') || 240);
const simdParam = params.get('simd');
const simd = simdParam === null || simdParam === 'auto' ? 'auto' : simdParam === 'true';
const mode = params.get('mode') || 'egocentric';
const status = document.getElementById('status');

async function main() {
  const egomap = await createEgomap({ simd });
  const assets = await loadCrowdAssets(egomap, params.get('motion') || 'clapping');
  const crowd = createCrowd(egomap, assets, 0, n, { mode });
  const { clip } = assets;
  // Warm-up so the engine has tiered the wasm code up.
  for (let f = 0; f < Math.max(3, Math.ceil(600 / n)); f++) retargetCrowd(crowd, clip, f / clip.frameRate);
  const start = performance.now();
  for (let f = 0; f < frames; f++) retargetCrowd(crowd, clip, (f % clip.frameCount) / clip.frameRate);
  const msPerFrame = (performance.now() - start) / frames;

  // requestAnimationFrame with the crowd in every frame, for two seconds.
  const rafFrames = await new Promise((resolve) => {
    let count = 0;
    const t0 = performance.now();
    function step(now) {
      retargetCrowd(crowd, clip, (count % clip.frameCount) / clip.frameRate);
      count++;
      if (now - t0 < 2000) requestAnimationFrame(step);
      else resolve({ count, seconds: (performance.now() - t0) / 1000 });
    }
    requestAnimationFrame(step);
  });
  const hips = crowd[0].retargeter.targetLocalTranslations;
  window.result = { characters: n, simd: egomap.simd, mode, frames, msPerFrame,
    msPerCharacterFrame: msPerFrame / n, retargetFps: 1000 / msPerFrame,
    rafFps: rafFrames.count / rafFrames.seconds, finite: Number.isFinite(hips[0] + hips[1] + hips[2]) };
  status.textContent = JSON.stringify(window.result, null, 1);
  // ?keep=1 keeps the crowd for window.crowdLoop(frames) -> ms per frame, which a benchmark can
  // run again between CPU-time readings (bench/simd_bench.mjs, bench/crowd_browser.mjs).
  if (params.get('keep') === '1') {
    window.crowdLoop = (count) => {
      const t0 = performance.now();
      for (let f = 0; f < count; f++) retargetCrowd(crowd, clip, (f % clip.frameCount) / clip.frameRate);
      return (performance.now() - t0) / count;
    };
    return;
  }
  for (const c of crowd) c.retargeter.delete();
  assets.delete();
}

main().catch((error) => {
  window.result = { error: String(error && error.message || error) };
  status.textContent = `error: ${window.result.error}`;
});
