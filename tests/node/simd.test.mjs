// The two WebAssembly builds (scripts/build-wasm): createEgomap() picks the SIMD128 one by feature
// detection where the engine supports it, simd: false the plain one, and both agree with the
// native build within 1e-5 m on the shipped contact motion.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { wasmDist, readBytes, runCli, nativeCli, retargetCase, forwardKinematics } from
  './helpers.mjs';

const which = retargetCase();
const haveSimd = existsSync(join(wasmDist, 'egomap_wasm_node_simd.wasm'));
const wrapper = await import(pathToFileURL(join(wasmDist, 'egomap.js')).href);

test('feature detection: Node 20 runs SIMD128 and createEgomap loads that build', {
  skip: !haveSimd && 'no SIMD build in dist/' }, async () => {
  assert.equal(wrapper.wasmSimdSupported(), true);
  const auto = await wrapper.createEgomap();
  assert.equal(auto.simd, true);
  const plain = await wrapper.createEgomap({ simd: false });
  assert.equal(plain.simd, false);
  // A caller's own bytes are taken as they are (a plain build unless simd: true says otherwise).
  const own = await wrapper.createEgomap({
    wasmBinary: readFileSync(join(wasmDist, 'egomap_wasm_node.wasm')) });
  assert.equal(own.simd, false);
  // The SIMD build really is a different binary (it holds v128 instructions).
  const simdBytes = readFileSync(join(wasmDist, 'egomap_wasm_node_simd.wasm'));
  const plainBytes = readFileSync(join(wasmDist, 'egomap_wasm_node.wasm'));
  assert.notDeepEqual(simdBytes, plainBytes);
});

function positionsOf(egomap, mode) {
  const sourceAsset = egomap.loadAsset(readBytes(which.source), '', which.source);
  const targetAsset = egomap.loadAsset(readBytes(which.target), '', which.target);
  const source = egomap.buildCharacter(sourceAsset, { name: 'source' });
  const target = egomap.buildCharacter(targetAsset, { name: 'target' });
  const motion = which.motion ? egomap.loadAsset(readBytes(which.motion), '', which.motion) : null;
  const clip = motion ? egomap.remapClip(motion, 0, source) : sourceAsset.clip(0);
  const r = egomap.createRetargeter(source, target, { mode, debug: false });
  const frames = [];
  for (let f = 0; f < clip.frameCount; f++) {
    r.sampleClip(clip, f / clip.frameRate);
    r.retarget();
    frames.push(forwardKinematics(target.parents, r.targetLocalRotations,
      r.targetLocalTranslations, r.targetLocalScales));
  }
  const joints = target.resolvedJoints;
  for (const o of [r, clip, source, target, sourceAsset, targetAsset, motion]) o?.delete();
  return { frames, joints };
}

for (const mode of ['egocentric', 'baseline']) {
  test(`native, plain WASM and SIMD WASM ${mode} retargeting agree within 1e-5 m`, {
    skip: !which ? 'no character/motion available' : !haveSimd ? 'no SIMD build in dist/' :
      !existsSync(nativeCli) ? `native CLI missing at ${nativeCli}` : false }, async (t) => {
    const dir = mkdtempSync(join(tmpdir(), 'egomap-simd-'));
    const args = ['retarget', '--source', which.source, '--target', which.target, '--mode', mode,
      '--out', join(dir, 'out.glb'), '--report', join(dir, 'report.json')];
    if (which.motion) args.push('--motion', which.motion);
    const run = runCli(args);
    assert.equal(run.status, 0, run.stderr);
    const report = JSON.parse(readFileSync(join(dir, 'report.json'), 'utf8'));
    const simd = positionsOf(await wrapper.createEgomap({ simd: true }), mode);
    const plain = positionsOf(await wrapper.createEgomap({ simd: false }), mode);
    assert.equal(simd.frames.length, report.frames);
    let worstNative = 0;
    let worstBuilds = 0;
    for (let f = 0; f < report.frames; f++) {
      for (const [bone, track] of Object.entries(report.positionsWorld)) {
        const j = simd.joints[bone];
        for (let k = 0; k < 3; k++) {
          const s = simd.frames[f][16 * j + 12 + k];
          const p = plain.frames[f][16 * j + 12 + k];
          worstNative = Math.max(worstNative, Math.abs(s - track[f][k]), Math.abs(p - track[f][k]));
          worstBuilds = Math.max(worstBuilds, Math.abs(s - p));
        }
      }
    }
    t.diagnostic(`WASM-native ${worstNative} m, SIMD-plain ${worstBuilds} m`);
    assert.ok(worstNative <= 1e-5, `largest WASM-native difference ${worstNative} m`);
    assert.ok(worstBuilds <= 1e-5, `largest SIMD-plain difference ${worstBuilds} m`);
  });
}
