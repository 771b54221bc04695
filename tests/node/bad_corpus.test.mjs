// The bad-file corpus (tests/corpus/bad/, expected errors in expected.json) through the WASM
// build: each file must raise a JS Error carrying the core's message, never abort the module; the
// files marked ok must build a character. Then 100 000 retargeted frames keep the wasm heap size
// (docs/hardening.md).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { loadEgomap, readBytes, repoRoot, retargetCase } from './helpers.mjs';

const badDir = join(repoRoot, 'tests', 'corpus', 'bad');
const expected = JSON.parse(readFileSync(join(badDir, 'expected.json'), 'utf8'));
const performerPath = join(repoRoot, 'assets', 'characters', 'performer.glb');

function expectError(fn, substring, file) {
  let error = null;
  try {
    const r = fn();
    if (r && typeof r.delete === 'function') r.delete();
  } catch (e) {
    error = e;
  }
  assert.ok(error, `${file}: expected an Error containing "${substring}", got success`);
  assert.ok(error instanceof Error, `${file}: threw a non-Error ${error}`);
  assert.ok(error.message.includes(substring),
    `${file}: expected "${substring}" in the message, got "${error.message}"`);
}

for (const [file, c] of Object.entries(expected)) {
  if (file.startsWith('_')) continue;
  const skip = c.api === 'calibration' ?
    'the WASM module has no calibration JSON entry point (native test covers it)' : false;
  test(`bad corpus: ${file} (${c.api})`, { skip }, async () => {
    const egomap = await loadEgomap();
    const bytes = readBytes(join(badDir, file));
    const text = new TextDecoder().decode(bytes);
    if (c.api === 'asset') {
      expectError(() => egomap.loadAsset(bytes, '', file), c.error, file);
    } else if (c.api === 'character') {
      let asset = null;
      try {
        asset = egomap.loadAsset(bytes, '', file);
      } catch (e) {
        assert.ok(!c.ok && e.message.includes(c.error), `${file}: load failed: ${e.message}`);
        return;
      }
      try {
        if (c.ok) egomap.buildCharacter(asset, { name: file }).delete();
        else expectError(() => egomap.buildCharacter(asset, { name: file }), c.error, file);
      } finally {
        asset.delete();
      }
    } else {
      // Measurements and mapping JSON reach the core through buildCharacter.
      const asset = egomap.loadAsset(readBytes(performerPath), '', 'performer.glb');
      try {
        const options = c.api === 'mapping' ? { mapping: text } : { measurements: text };
        expectError(() => egomap.buildCharacter(asset, options), c.error, file);
      } finally {
        asset.delete();
      }
    }
    // The module still works after the error (no abort, no corrupted state).
    const again = egomap.loadAsset(readBytes(performerPath), '', 'performer.glb');
    assert.ok(again.jointCount > 0);
    again.delete();
  });
}

test('100 000 retargeted frames keep the wasm heap size', { skip: !retargetCase() },
  async () => {
    const egomap = await loadEgomap();
    const which = retargetCase();
    const sourceAsset = egomap.loadAsset(readBytes(which.source), '', 'source');
    const targetAsset = egomap.loadAsset(readBytes(which.target), '', 'target');
    const source = egomap.buildCharacter(sourceAsset);
    const target = egomap.buildCharacter(targetAsset);
    const r = egomap.createRetargeter(source, target, { debug: false });
    try {
      const rotations = new Float32Array(r.sourceLocalRotations.length);
      rotations.set(r.sourceLocalRotations);
      const q = Math.SQRT1_2;
      for (let f = 0; f < 10; f++) r.retarget();
      const heapBefore = egomap.module.HEAP8.length;
      for (let f = 0; f < 100000; f++) {
        // Alternate the rest pose and every joint turned 90 degrees about x.
        if (f % 2 === 0) {
          r.retarget(rotations);
        } else {
          for (let i = 0; i < rotations.length; i += 4) r.sourceLocalRotations.set([q, 0, 0, q], i);
          r.retarget();
        }
      }
      assert.equal(egomap.module.HEAP8.length, heapBefore, 'the wasm heap grew');
      for (const v of r.targetLocalRotations) assert.ok(Number.isFinite(v));
    } finally {
      r.delete();
      source.delete();
      target.delete();
      sourceAsset.delete();
      targetAsset.delete();
    }
  });
