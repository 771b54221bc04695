// Loading through WebAssembly: every shipped asset and every shared data file loads with the same
// joint / clip counts as natively, humanoids become characters, bad files raise JS Errors whose
// message is the native CLI's, and nothing aborts the module.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, writeFileSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, dirname, join } from 'node:path';
import { loadEgomap, readBytes, listFiles, repoRoot, sharedData, haveSharedData, runCli,
  nativeCli } from './helpers.mjs';

const shipped = [
  ...listFiles(join(repoRoot, 'assets', 'characters'), ['.glb', '.vrm']),
  ...listFiles(join(repoRoot, 'assets', 'motions'), ['.glb', '.bvh']),
];
const shared = haveSharedData ? [
  ...listFiles(join(sharedData, 'characters'), ['.glb', '.vrm', '.bvh']),
  ...listFiles(join(sharedData, 'motions'), ['.bvh', '.vrma']),
] : [];

test('the module loads and knows the canonical humanoid', async () => {
  const egomap = await loadEgomap();
  assert.equal(egomap.humanBoneNames.length, 22);
  assert.equal(egomap.humanBoneNames[0], 'hips');
  assert.ok(egomap.humanBoneNames.includes('leftLowerArm'));
  assert.equal(egomap.limbSegmentNames.length, 8);
  assert.equal(egomap.trunkTriangles.length % 3, 0);
  for (const v of egomap.trunkTriangles) assert.ok(v < egomap.trunkVertexCount);
});

test('there are files to load', () => {
  assert.ok(shipped.length + shared.length > 0, 'neither assets/ nor ../shared/data has files');
});

// Native `egomap info` is the reference for counts when it is built.
function nativeInfo(path) {
  if (!existsSync(nativeCli)) return null;
  const r = runCli(['info', path]);
  if (r.status !== 0) return null;
  try { return JSON.parse(r.stdout); } catch { return null; }
}

for (const path of [...shipped, ...shared]) {
  test(`loads ${path.replace(repoRoot + '/', '').replace(sharedData + '/', 'shared/')}`,
    async () => {
      const egomap = await loadEgomap();
      const bytes = readBytes(path);
      // Debian's meshoptimizer is a native library: the wasm build says it cannot decode.
      if (new TextDecoder().decode(bytes.subarray(0, 1 << 20)).includes('EXT_meshopt_compression')) {
        assert.throws(() => egomap.loadAsset(bytes, '', basename(path)),
          /EXT_meshopt_compression, which this build \(WebAssembly\) cannot decode/);
        return;
      }
      const asset = egomap.loadAsset(bytes, '', basename(path));
      try {
        assert.ok(asset.jointCount > 0);
        assert.equal(asset.jointNames.length, asset.jointCount);
        for (let i = 0; i < asset.jointCount; i++) assert.ok(asset.parents[i] < i);
        const info = nativeInfo(path);
        if (info) {
          // info counts the humanoid candidates (skin joints); the asset has every node.
          assert.ok(asset.jointCount >= info.joints, 'fewer joints than native');
          for (const name of info.jointNames || []) assert.ok(asset.jointNames.includes(name), name);
          assert.equal(asset.clips.length, info.clips.length, 'clip count differs from native');
          info.clips.forEach((c, i) => assert.equal(asset.clips[i].frameCount, c.frames));
        }
        // Sampling fills unit quaternions.
        if (asset.clips.length > 0) {
          asset.sampleClip(0, 0.5 * asset.clips[0].duration);
          const r = asset.localRotations;
          for (let j = 0; j < asset.jointCount; j++) {
            const len = Math.hypot(r[4 * j], r[4 * j + 1], r[4 * j + 2], r[4 * j + 3]);
            assert.ok(Math.abs(len - 1) < 1e-3, `joint ${j} rotation has length ${len}`);
          }
        }
        // Humanoids build characters; the others say which bones are missing.
        const isHumanoidFile = !/nonhumanoid|\.vrma$/i.test(path);
        let character = null;
        try {
          character = egomap.buildCharacter(asset, { name: 'x' });
        } catch (error) {
          assert.ok(!isHumanoidFile || /not a humanoid|greenman/.test(error.message + path),
            error.message);
          assert.match(error.message, /: /);
        }
        if (character) {
          assert.ok(character.height > 0.3, `height ${character.height}`);
          assert.ok('leftLowerArm' in character.humanoid);
          character.delete();
        }
      } finally {
        asset.delete();
      }
    });
}

test('a non-humanoid is rejected with the native message', { skip: !haveSharedData }, async () => {
  const egomap = await loadEgomap();
  const path = join(sharedData, 'characters', 'khronos_Fox_nonhumanoid.glb');
  const asset = egomap.loadAsset(readBytes(path), '', basename(path));
  let message = null;
  try {
    egomap.buildCharacter(asset);
  } catch (error) {
    message = error.message;
  } finally {
    asset.delete();
  }
  assert.ok(message, 'the fox must not become a character');
  assert.match(message, /not a humanoid: missing [a-zA-Z]+/);
  assert.ok(message.startsWith(basename(path) + ': '));
  const out = join(mkdtempSync(join(tmpdir(), 'egomap-')), 'out.glb');
  const r = runCli(['retarget', '--source', path, '--target', path, '--out', out]);
  assert.equal(r.status, 1);
  // The CLI names the file by its path where the page names it by its file name.
  assert.equal(r.stderr.trim(), `egomap: ${dirname(path)}/${message}`);
});

// Malformed files written to a temporary folder, so the native CLI can read the same bytes.
function malformedFiles() {
  const dir = mkdtempSync(join(tmpdir(), 'egomap-bad-'));
  const files = [];
  const add = (name, bytes) => {
    const path = join(dir, name);
    writeFileSync(path, bytes);
    files.push(path);
  };
  const someGlb = [...shipped, ...shared].find((p) => p.endsWith('.glb'));
  if (someGlb) {
    const good = readBytes(someGlb);
    add('truncated.glb', good.subarray(0, Math.min(200, good.length - 1)));
    const wrongLength = Uint8Array.from(good);
    new DataView(wrongLength.buffer).setUint32(8, good.length + 1000, true);
    add('wrong_length.glb', wrongLength);
  }
  add('bad_magic.glb', Uint8Array.from([0x67, 0x6c, 0x54, 0x47, 2, 0, 0, 0, 12, 0, 0, 0]));
  add('bad_json.gltf', new TextEncoder().encode('{"asset": {"version": "2.0"}, "nodes": [ '));
  add('not_gltf.gltf', new TextEncoder().encode('{"asset": 3, "nodes": "x"}'));
  add('frames.bvh', new TextEncoder().encode(
    'HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition ' +
    'Zrotation Xrotation Yrotation\n End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 3\n' +
    'Frame Time: 0.033333\n0 0 0 0 0 0\n'));
  add('nan.bvh', new TextEncoder().encode(
    'HIERARCHY\nROOT Hips\n{\n OFFSET 0 nan 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n' +
    ' End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.033333\n0 0 0\n'));
  add('garbage.bin', Uint8Array.from({ length: 64 }, (_, i) => (i * 37 + 11) & 0xff));
  add('empty.glb', new Uint8Array(0));
  return files;
}

test('malformed files raise Errors with the native CLI message, never an abort', async () => {
  const egomap = await loadEgomap();
  const target = [...shipped, ...shared].find((p) => p.endsWith('.glb'));
  for (const path of malformedFiles()) {
    let message = null;
    try {
      egomap.loadAsset(readBytes(path), '', basename(path)).delete();
    } catch (error) {
      assert.ok(error instanceof Error);
      message = error.message;
    }
    assert.ok(message, `${path} must be rejected`);
    assert.ok(message.includes(basename(path)), `the message names the file: ${message}`);
    assert.ok(message.length > basename(path).length + 10, `message too short: ${message}`);
    if (existsSync(nativeCli) && target) {
      const out = join(mkdtempSync(join(tmpdir(), 'egomap-')), 'out.glb');
      const r = runCli(['retarget', '--source', path, '--target', target, '--out', out]);
      assert.equal(r.status, 1, `native CLI accepted ${path}`);
      // The CLI names the file once, by the path it was given where the module names it by its
      // file name; the rest is the same text.
      const name = `${basename(path)}: `;
      const rest = message.startsWith(name) ? message.slice(name.length) : message;
      assert.equal(r.stderr.trim(), `egomap: ${path}: ${rest}`);
      assert.ok(!existsSync(out));
    }
  }
  // The module still works after all those errors.
  assert.equal(egomap.humanBoneNames.length, 22);
});

test('bytes must be a Uint8Array: a string is refused before reaching wasm', async () => {
  const egomap = await loadEgomap();
  assert.throws(() => egomap.loadAsset('glTF...'), TypeError);
});

test('deleted objects refuse to be used', { skip: shipped.length + shared.length === 0 },
  async () => {
    const egomap = await loadEgomap();
    const path = [...shipped, ...shared].find((p) => p.endsWith('.glb'));
    const asset = egomap.loadAsset(readBytes(path));
    asset.delete();
    asset.delete();  // twice is harmless
    assert.throws(() => asset.sampleClip(0, 0), /deleted/);
    assert.throws(() => egomap.buildCharacter(asset), /deleted/);
  });
