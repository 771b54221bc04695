// The npm package's writeGlb / exportClip / retargetFiles write the same documents as `egomap retarget`
// (docs/io-gltf.md "Export"): for a textured glTF character and a VRM, the WebAssembly export and
// the native CLI's output have the same JSON but for the animation data, the same accessors and
// the same bytes in every original bufferView; the VRMA and BVH load back.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, join } from 'node:path';
import { loadEgomap, readBytes, repoRoot, runCli, nativeCli, sharedData, haveSharedData } from './helpers.mjs';

function parseGlb(bytes) {
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const jsonLength = view.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonLength)));
  const binStart = 20 + jsonLength + 8;
  return { json, bin: bytes.subarray(binStart, binStart + view.getUint32(20 + jsonLength, true)) };
}

const motion = join(repoRoot, 'assets/motions/hand_over_mouth.glb');
const targets = haveSharedData ? [
  join(sharedData, 'characters/khronos_CesiumMan.glb'),
  join(sharedData, 'characters/vrmc_isBinary_Overrides.vrm'),
] : [];

for (const targetPath of targets) {
  test(`wasm export of ${basename(targetPath)} is the CLI's document`,
    { skip: !existsSync(nativeCli) }, async () => {
      const format = targetPath.endsWith('.vrm') ? 'vrm' : 'glb';
      const dir = mkdtempSync(join(tmpdir(), 'egomap-export-'));
      const out = join(dir, `out.${format}`);
      const run = runCli(['retarget', '--source', motion, '--target', targetPath, '--out', out]);
      assert.equal(run.status, 0, run.stderr);
      const cli = parseGlb(readBytes(out));

      const egomap = await loadEgomap();
      const sourceAsset = egomap.loadAsset(readBytes(motion), '', 'motion');
      const targetAsset = egomap.loadAsset(readBytes(targetPath), '', basename(targetPath));
      const source = egomap.buildCharacter(sourceAsset);
      const target = egomap.buildCharacter(targetAsset);
      const retargeter = egomap.createRetargeter(source, target);
      const clip = sourceAsset.clip(0);
      const result = retargeter.retargetClip(clip);
      try {
        const wasm = parseGlb(egomap.exportClip(targetAsset, target, result, format).bytes);
        const viaWriteGlb = parseGlb(egomap.writeGlb(targetAsset, [result]));
        for (const doc of [wasm, viaWriteGlb]) {
          const strip = (j) => { const c = { ...j }; for (const k of ['animations', 'accessors', 'bufferViews', 'buffers']) delete c[k]; return c; };
          assert.deepEqual(strip(doc.json), strip(cli.json));
          assert.equal(doc.json.accessors.length, cli.json.accessors.length);
          assert.equal(doc.json.animations.length, 1);
          assert.equal(doc.json.animations[0].channels.length, cli.json.animations[0].channels.length);
          const original = parseGlb(readBytes(targetPath));
          original.json.bufferViews.forEach((v, i) => {
            const a = doc.bin.subarray(v.byteOffset || 0, (v.byteOffset || 0) + v.byteLength);
            const b = original.bin.subarray(v.byteOffset || 0, (v.byteOffset || 0) + v.byteLength);
            assert.ok(Buffer.from(a).equals(Buffer.from(b)), `bufferView ${i}`);
          });
        }
        for (const f of ['vrma', 'bvh']) {
          const bytes = egomap.exportClip(targetAsset, target, result, f).bytes;
          const back = egomap.loadAsset(bytes, '', `out.${f}`);
          assert.equal(back.format, f);
          assert.equal(back.clips.length, 1);
          back.delete();
        }
        assert.throws(() => egomap.exportClip(targetAsset, target, result, 'fbx'), /unknown output format 'fbx'/);
        // retargetFiles, the CLI's path in one call: the same bytes as the steps above, in every
        // format (the same WebAssembly arithmetic).
        const files = { source: { name: 'motion.glb', bytes: readBytes(motion) },
          target: { name: basename(targetPath), bytes: readBytes(targetPath) } };
        for (const f of [format, 'vrma', 'bvh']) {
          const one = egomap.retargetFiles({ ...files, format: f });
          const steps = egomap.exportClip(targetAsset, target, result, f);
          assert.ok(Buffer.from(one.bytes).equals(Buffer.from(steps.bytes)), `retargetFiles ${f}`);
        }
        assert.throws(() => egomap.retargetFiles({ ...files, options: { clip: 'nope' } }),
          /has no clip 'nope'/);
        assert.throws(() => egomap.retargetFiles({ ...files, format: 'fbx' }),
          /unknown output format 'fbx'/);
      } finally {
        result.delete();
        clip.delete();
        retargeter.delete();
        for (const o of [source, target, sourceAsset, targetAsset]) o.delete();
      }
    });
}
