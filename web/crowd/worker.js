// One crowd worker: its own egomap instance and its slice of the crowd. Messages:
//   {type: 'init', first, count, motion, simd, shared?, stride}  -> {type: 'ready', jointCounts}
//   {type: 'frame', t}  -> {type: 'done', ms, rotations?}  (rotations only without shared memory)
// Character i's local rotations (x, y, z, w per joint) go to floats [i * stride, ...) of `shared`.
import { createEgomap } from '/wasm/egomap.js';
import { loadCrowdAssets, createCrowd, retargetCrowd } from '/web/crowd/crowd.js';

let crowd = null;
let clip = null;
let shared = null;
let stride = 0;
let first = 0;

self.onmessage = async ({ data }) => {
  try {
    if (data.type === 'init') {
      const egomap = await createEgomap({ simd: data.simd });
      const assets = await loadCrowdAssets(egomap, data.motion);
      clip = assets.clip;
      crowd = createCrowd(egomap, assets, data.first, data.count);
      first = data.first;
      stride = data.stride;
      shared = data.shared ? new Float32Array(data.shared) : null;
      self.postMessage({ type: 'ready', simd: egomap.simd,
        jointCounts: crowd.map((c) => c.retargeter.targetLocalRotations.length / 4) });
    } else if (data.type === 'frame') {
      const start = performance.now();
      retargetCrowd(crowd, clip, data.t);
      const out = shared || new Float32Array(crowd.length * stride);
      const base = shared ? first : 0;
      crowd.forEach((c, k) => out.set(c.retargeter.targetLocalRotations, (base + k) * stride));
      const ms = performance.now() - start;
      if (shared) self.postMessage({ type: 'done', ms });
      else self.postMessage({ type: 'done', ms, rotations: out }, [out.buffer]);
    }
  } catch (error) {
    self.postMessage({ type: 'error', message: String(error && error.message || error) });
  }
};
