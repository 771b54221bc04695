// Compressed glTF in both builds (docs/io-gltf.md "Compressed files"): Draco- and meshopt-
// compressed copies of shipped characters, made here with npm @gltf-transform/cli, load natively
// (Debian libdraco / libmeshoptimizer) and through WebAssembly (egomap.js decodes them with npm
// draco3d / meshoptimizer before the core reads them) into the same character as the original.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, join } from 'node:path';
import { MeshoptDecoder } from 'meshoptimizer';
import draco3d from 'draco3d';
import { loadEgomap, readBytes, repoRoot, runCli, nativeCli, sharedData, haveSharedData } from './helpers.mjs';

const gltfTransform = join(repoRoot, 'node_modules/.bin/gltf-transform');
const inputs = [join(repoRoot, 'assets/characters/child.glb')];
if (haveSharedData) inputs.push(join(sharedData, 'characters/khronos_CesiumMan.glb'));
const dir = mkdtempSync(join(tmpdir(), 'egomap-compressed-'));

function compress(input, kind) {
  const out = join(dir, `${basename(input, '.glb')}_${kind}.glb`);
  const r = spawnSync(gltfTransform, [kind, input, out], { encoding: 'utf8' });
  assert.equal(r.status, 0, r.stderr);
  const text = new TextDecoder().decode(readBytes(out).subarray(0, 1 << 16));
  assert.ok(text.includes(kind === 'draco' ? 'KHR_draco_mesh_compression' : 'EXT_meshopt_compression'));
  return out;
}

let decodersPromise = null;
function decoders() {
  if (!decodersPromise) {
    decodersPromise = (async () => {
      await MeshoptDecoder.ready;
      return { meshopt: MeshoptDecoder, draco: await draco3d.createDecoderModule({}) };
    })();
  }
  return decodersPromise;
}

function characterOf(egomap, bytes, name, options) {
  const asset = egomap.loadAsset(bytes, '', name, options);
  const character = egomap.buildCharacter(asset);
  const result = { joints: asset.jointNames, meshes: asset.meshCount, height: character.height, asset, character };
  return result;
}

for (const input of inputs) {
  for (const kind of ['draco', 'meshopt']) {
    test(`${kind} copy of ${basename(input)} loads natively and in WebAssembly`,
      { skip: !existsSync(gltfTransform) }, async () => {
        const file = compress(input, kind);
        const egomap = await loadEgomap();
        const plain = characterOf(egomap, readBytes(input), basename(input));
        const bytes = readBytes(file);
        // Without decoders the core names the extension it cannot decode.
        assert.throws(() => egomap.loadAsset(bytes, '', basename(file)),
          kind === 'draco' ? /KHR_draco_mesh_compression, which this build \(WebAssembly\) cannot decode/
            : /EXT_meshopt_compression, which this build \(WebAssembly\) cannot decode/);
        const packed = characterOf(egomap, bytes, basename(file), { decoders: await decoders() });
        assert.deepEqual(packed.joints, plain.joints);
        assert.equal(packed.meshes, plain.meshes);
        // Quantized positions (gltf-transform's defaults) move vertices by well under a millimetre.
        assert.ok(Math.abs(packed.height - plain.height) < 2e-3, `${packed.height} vs ${plain.height}`);
        // The decoded document writes out without compression and reloads without decoders.
        const glb = egomap.writeGlb(packed.asset, []);
        const text = new TextDecoder().decode(glb.subarray(0, 1 << 16));
        assert.ok(!text.includes('KHR_draco_mesh_compression') && !text.includes('EXT_meshopt_compression'));
        const again = characterOf(egomap, glb, 'again.glb');
        assert.ok(Math.abs(again.height - packed.height) < 1e-6);
        for (const c of [plain, packed, again]) { c.character.delete(); c.asset.delete(); }
        // Native: the same height from `egomap info`.
        if (existsSync(nativeCli)) {
          const a = runCli(['info', input]);
          const b = runCli(['info', file]);
          assert.equal(b.status, 0, b.stderr);
          const ha = JSON.parse(a.stdout).height, hb = JSON.parse(b.stdout).height;
          assert.ok(Math.abs(ha - hb) < 2e-3, `native ${hb} vs ${ha}`);
          assert.ok(Math.abs(hb - packed.height) < 1e-4, `native ${hb} vs wasm ${packed.height}`);
        }
      });
  }
}

test('the VALID avatar (EXT_meshopt_compression + KHR_mesh_quantization) loads in WebAssembly',
  { skip: !haveSharedData }, async () => {
    const path = join(sharedData, 'characters/valid_White_F_2_Busi.glb');
    const egomap = await loadEgomap();
    const c = characterOf(egomap, readBytes(path), basename(path), { decoders: await decoders() });
    try {
      assert.ok(c.meshes > 0);
      if (existsSync(nativeCli)) {
        const info = JSON.parse(runCli(['info', path]).stdout);
        assert.ok(Math.abs(info.height - c.height) < 1e-4, `native ${info.height} vs wasm ${c.height}`);
        assert.equal(c.asset.clips.length, info.clips.length);
      }
    } finally {
      c.character.delete();
      c.asset.delete();
    }
  });
