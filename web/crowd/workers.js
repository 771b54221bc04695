// The crowd spread over Web Workers (worker.js). Every frame the page sends the clip time to all
// workers and waits for all of them; the result is checked against the same characters retargeted
// on this thread (the same wasm build gives the same bits). Sets window.result.
import { createEgomap } from '/wasm/egomap.js';
import { loadCrowdAssets, createCrowd, retargetCrowd } from '/web/crowd/crowd.js';

const params = new URLSearchParams(location.search);
const n = Number(params.get('n') || 200);
const workerCount = Math.max(1, Number(params.get('workers') || navigator.hardwareConcurrency || 2));
const frames = Number(params.get('frames') || 120);
const motion = params.get('motion') || 'clapping';
const simdParam = params.get('simd');
const simd = simdParam === null || simdParam === 'auto' ? 'auto' : simdParam === 'true';
const status = document.getElementById('status');
const STRIDE = 4 * 128;  // floats per character: up to 128 joints

function call(worker, message, transfer = []) {
  return new Promise((resolve, reject) => {
    worker.onmessage = ({ data }) => (data.type === 'error' ? reject(new Error(data.message))
      : resolve(data));
    worker.postMessage(message, transfer);
  });
}

async function main() {
  const sharedOk = typeof SharedArrayBuffer === 'function' && self.crossOriginIsolated;
  const shared = sharedOk ? new SharedArrayBuffer(4 * STRIDE * n) : null;
  const rotations = shared ? new Float32Array(shared) : new Float32Array(STRIDE * n);
  const workers = [];
  const slices = [];
  for (let w = 0, first = 0; w < workerCount; w++) {
    const count = Math.floor(n / workerCount) + (w < n % workerCount ? 1 : 0);
    workers.push(new Worker('/web/crowd/worker.js', { type: 'module' }));
    slices.push({ first, count });
    first += count;
  }
  const ready = await Promise.all(workers.map((worker, w) => call(worker,
    { type: 'init', ...slices[w], motion, simd, shared, stride: STRIDE })));
  if (ready.some((r) => r.jointCounts.some((j) => j * 4 > STRIDE))) {
    throw new Error('a character has more than 128 joints');
  }

  const egomap = await createEgomap({ simd });
  const assets = await loadCrowdAssets(egomap, motion);
  const { clip } = assets;
  const frame = async (t) => {
    const replies = await Promise.all(workers.map((worker) => call(worker, { type: 'frame', t })));
    if (!shared) {
      replies.forEach((r, w) => rotations.set(r.rotations, slices[w].first * STRIDE));
    }
    return Math.max(...replies.map((r) => r.ms));
  };
  for (let f = 0; f < 10; f++) await frame(f / clip.frameRate);  // warm-up
  let slowestWorkerMs = 0;
  const start = performance.now();
  for (let f = 0; f < frames; f++) {
    slowestWorkerMs += await frame((f % clip.frameCount) / clip.frameRate);
  }
  const msPerFrame = (performance.now() - start) / frames;

  // The first and the last character again on this thread, through the same frames (the foot
  // planting keeps state from frame to frame, so the same history gives the same pose).
  const times = [];
  for (let f = 0; f < 10; f++) times.push(f / clip.frameRate);
  for (let f = 0; f < frames; f++) times.push((f % clip.frameCount) / clip.frameRate);
  let maxDifference = 0;
  for (const index of [0, n - 1]) {
    const [check] = createCrowd(egomap, assets, index, 1);
    for (const t of times) retargetCrowd([check], clip, t);
    const expected = check.retargeter.targetLocalRotations;
    for (let k = 0; k < expected.length; k++) {
      maxDifference = Math.max(maxDifference, Math.abs(expected[k] - rotations[index * STRIDE + k]));
    }
    check.retargeter.delete();
  }
  window.result = { characters: n, workers: workerCount, simd: ready[0].simd,
    crossOriginIsolated: self.crossOriginIsolated, sharedArrayBuffer: !!shared, frames, msPerFrame,
    fps: 1000 / msPerFrame, slowestWorkerMsPerFrame: slowestWorkerMs / frames, maxDifference };
  status.textContent = JSON.stringify(window.result, null, 1);
  workers.forEach((w) => w.terminate());
  assets.delete();
}

main().catch((error) => {
  window.result = { error: String(error && error.message || error) };
  status.textContent = `error: ${window.result.error}`;
});
