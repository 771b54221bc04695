// The one options schema (core/include/egomap/retarget_options.h) as JS sees it: defaultOptions()
// and optionInfos come from the core, createRetargeter merges over them, every option can be set
// and reaches the core, and the .d.ts files declare exactly the core's fields (this test fails
// when a field is added on one side only). Also the rig entry point without files.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { loadEgomap, readBytes, repoRoot, sharedData, haveSharedData } from './helpers.mjs';
import { currentBody, dtsPath, retargetOptionsBody } from '../../tools/gen_dts.mjs';

const TS_TYPE = { bool: 'boolean', int: 'number', float: 'number', mode: 'RetargetMode' };

// The fields of `interface NAME ... {` in a .d.ts: name -> declared type.
function interfaceFields(path, name) {
  const text = readFileSync(path, 'utf8');
  const start = text.search(new RegExp(`export interface ${name}\\b[^{]*\\{`));
  assert.ok(start >= 0, `${path}: no interface ${name}`);
  let depth = 0;
  let end = start;
  for (let i = text.indexOf('{', start); i < text.length; i++) {
    if (text[i] === '{') depth++;
    if (text[i] === '}' && --depth === 0) { end = i; break; }
  }
  const body = text.slice(text.indexOf('{', start) + 1, end).replace(/\/\*[\s\S]*?\*\//g, '')
    .replace(/\/\/.*$/gm, '');
  const fields = {};
  for (const m of body.matchAll(/^\s*(?:readonly\s+)?(\w+)(\??):\s*([^;]+);/gm)) {
    fields[m[1]] = m[3].trim();
  }
  return fields;
}

test('defaultOptions() and optionInfos come from the core, debug off', async () => {
  const egomap = await loadEgomap();
  const defaults = egomap.defaultOptions();
  const names = egomap.optionInfos.map((o) => o.name);
  assert.deepEqual(Object.keys(defaults).sort(), [...names].sort());
  for (const info of egomap.optionInfos) {
    assert.equal(defaults[info.name], info.default, info.name);
    assert.ok(info.help.length > 0, info.name);
  }
  // The values the docs state (docs/choices.md); debug used to default to true in JS only.
  assert.equal(defaults.debug, false);
  assert.equal(defaults.mode, 'egocentric');
  assert.equal(defaults.passes, 2);
  assert.equal(defaults.passStep, 0.5);
  assert.ok(Math.abs(defaults.importanceCutoff - 1e-4) < 1e-9);
  assert.equal(egomap.optionInfos.find((o) => o.name === 'passStep').range, 'in (0, 1]');
  assert.equal(egomap.optionInfos.find((o) => o.name === 'armPair').flag, 'no-arm-pair');
  // A fresh object each time: changing one does not change the next.
  defaults.passes = 3;
  assert.equal(egomap.defaultOptions().passes, 2);
  assert.equal(egomap.egocentricJointCount, 8);
});

test('the .d.ts files declare exactly the core options with their types', async () => {
  const egomap = await loadEgomap();
  const core = Object.fromEntries(egomap.optionInfos.map((o) => [o.name, TS_TYPE[o.type]]));
  const wasm = interfaceFields(join(repoRoot, 'wasm', 'egomap.d.ts'), 'RetargetOptions');
  assert.deepEqual(wasm, core, 'wasm/egomap.d.ts RetargetOptions differs from the core');
  // The interface is generated from the core's list, help and defaults included.
  assert.equal(currentBody(readFileSync(dtsPath, 'utf8')), retargetOptionsBody(egomap.optionInfos),
    'wasm/egomap.d.ts RetargetOptions is not what the core generates: run node tools/gen_dts.mjs');
  // The three.js adapter takes them all (it extends Partial<RetargetOptions>) and adds only its own.
  const three = readFileSync(join(repoRoot, 'packages', 'egomap', 'src', 'three.d.ts'), 'utf8');
  assert.match(three, /interface ThreeRetargeterOptions extends Partial<RetargetOptions>/);
  const own = interfaceFields(join(repoRoot, 'packages', 'egomap', 'src', 'three.d.ts'),
    'ThreeRetargeterOptions');
  for (const name of Object.keys(own)) {
    assert.ok(!(name in core), `three.d.ts redeclares core option ${name}`);
  }
  // The package re-exports the types.
  const index = readFileSync(join(repoRoot, 'packages', 'egomap', 'src', 'index.d.ts'), 'utf8');
  for (const type of ['RetargetOptions', 'RetargetOptionInfo', 'RigArrays']) {
    assert.match(index, new RegExp(`\\b${type}\\b`), `index.d.ts does not export ${type}`);
  }
});

async function characters(egomap) {
  const asset = (name) => egomap.loadAsset(readBytes(join(repoRoot, 'assets', 'characters',
    `${name}.glb`)), '', name);
  const a = asset('performer');
  const b = asset('child');
  const source = egomap.buildCharacter(a, { name: 'performer' });
  const target = egomap.buildCharacter(b, { name: 'child' });
  const load = (name) => egomap.loadAsset(readBytes(join(repoRoot, 'assets', 'motions',
    `${name}.glb`)), '', name);
  const motion = load('arms_crossed');
  const clip = egomap.remapClip(motion, 0, source);
  // The foot planting acts only where a source foot plants and lifts.
  const stepMotion = load('foot_touching_knee');
  const stepClip = egomap.remapClip(stepMotion, 0, source);
  // The reach lean acts only where a hand rests on a leg beyond the arm's reach: the alien's
  // hands on its knees (the child reaches them upright).
  const sitMotion = load('sitting_hands_on_knees');
  const sitClip = egomap.remapClip(sitMotion, 0, source);
  const d = asset('alien');
  const sitTarget = egomap.buildCharacter(d, { name: 'alien' });
  // The hand pair acts only where the source hands touch each other: fingertips on the head.
  const headMotion = load('hands_on_head');
  const headClip = egomap.remapClip(headMotion, 0, source);
  return { source, target, clip, stepClip, sitClip, sitTarget, headClip,
    free: () => [a, b, d, source, target, sitTarget, motion, clip, stepMotion, stepClip, sitMotion,
      sitClip, headMotion, headClip].forEach((o) => o.delete()) };
}

test('every option can be set from JS and reaches the core', { skip:
  !existsSync(join(repoRoot, 'assets', 'motions', 'arms_crossed.glb')) && 'assets not generated' },
async () => {
  const egomap = await loadEgomap();
  const c = await characters(egomap);
  try {
    const pose = (options, clip = c.clip, target = c.target) => {
      const r = egomap.createRetargeter(c.source, target, options);
      try {
        // Every frame up to 60 % of the clip, in order, compared over all of them: the foot planting
        // acts only on a foot it has seen planted and lifted.
        const step = 1 / 30;
        const rotations = [];
        for (let t = 0; t <= 0.6 * clip.duration; t += step) {
          r.sampleClip(clip, t);
          r.retarget(undefined, undefined, step);
          rotations.push(...r.targetLocalRotations);
        }
        return { options: r.options, rotations: Float32Array.from(rotations), debug: r.debugEnabled };
      } finally {
        r.delete();
      }
    };
    const reference = pose({});
    // The leg options act only where a foot plants, lifts or touches (foot_touching_knee); legs
    // that follow the source stand where the base puts them, planted or not, so the planting is
    // seen on the egocentric legs.
    const stepOptions = { footPlanting: { legsFollowSource: false }, legsFollowSource: {} };
    const stepReference = Object.fromEntries(Object.entries(stepOptions)
      .map(([name, options]) => [name, pose(options, c.stepClip)]));
    assert.deepEqual(reference.options, egomap.defaultOptions());
    assert.equal(reference.debug, false);
    // Each non-default value: it is what the retargeter holds, and it changes the result (the
    // options that only fill debug data or pick the mode are checked by their own effect).
    // Booleans are flipped from their defaults, so the list holds whichever way a default goes.
    const defaults = egomap.defaultOptions();
    const flipped = (names) => Object.fromEntries(names.map((n) => [n, !defaults[n]]));
    const changed = { epsilon: 0.05, passes: 1, passStep: 1, importanceCutoff: 0.01,
      mode: 'baseline', debug: true,
      ...flipped(['usePlanes', 'surfaceGap', 'trunkClearance', 'contactAnchor', 'armPair',
        'handPair', 'effectorExtent', 'footPlanting', 'legsFollowSource', 'reachLean', 'paper']) };
    assert.deepEqual(Object.keys(changed).sort(), egomap.optionInfos.map((o) => o.name).sort());
    const sitReference = pose({}, c.sitClip, c.sitTarget);
    const headReference = pose({}, c.headClip);
    for (const [name, value] of Object.entries(changed)) {
      const onStep = name in stepOptions;
      const onSit = name === 'reachLean';
      const onHead = name === 'handPair';
      const others = onStep ? stepOptions[name] : {};
      const got = onSit ? pose({ [name]: value }, c.sitClip, c.sitTarget)
        : onHead ? pose({ [name]: value }, c.headClip)
        : pose({ ...others, [name]: value }, onStep ? c.stepClip : c.clip);
      const base = onStep ? stepReference[name] : onSit ? sitReference
        : onHead ? headReference : reference;
      const expected = { ...egomap.defaultOptions(), ...others, [name]: value };
      // The retargeter holds the options in effect: `paper` turns the extensions off
      // (PaperOptions), so only its own field is compared.
      for (const key of name === 'paper' ? [name] : Object.keys(expected)) {
        if (typeof expected[key] === 'number') {
          assert.ok(Math.abs(got.options[key] - expected[key]) < 1e-7, `${name}: ${key}`);
        } else {
          assert.equal(got.options[key], expected[key], `${name}: ${key}`);
        }
      }
      if (name === 'debug') {
        assert.equal(got.debug, true);
        assert.deepEqual(got.rotations, base.rotations);
        continue;
      }
      let max = 0;
      for (let i = 0; i < got.rotations.length; i++) {
        max = Math.max(max, Math.abs(got.rotations[i] - base.rotations[i]));
      }
      assert.ok(max > 1e-6, `${name} = ${value} did not change the pose`);
    }
  } finally {
    c.free();
  }
});

test('options: unknown names, wrong types and bad ranges are refused with their names',
  { skip: !existsSync(join(repoRoot, 'assets', 'characters', 'child.glb')) && 'no assets' },
  async () => {
    const egomap = await loadEgomap();
    const c = await characters(egomap);
    try {
      const make = (options) => egomap.createRetargeter(c.source, c.target, options);
      assert.throws(() => make({ passstep: 0.3 }), /unknown option 'passstep' \(options: mode, /);
      assert.throws(() => make({ armPair: 'no' }), /armPair must be true or false, not "no"/);
      assert.throws(() => make({ passes: 1.5 }), /passes must be 1 to 4, not 1.5/);
      assert.throws(() => make({ passes: 5 }), /retargeter: passes must be 1 to 4/);
      assert.throws(() => make({ epsilon: -1 }), /epsilon must be a positive finite number/);
      assert.throws(() => make({ mode: 'sideways' }), /mode must be egocentric or baseline/);
      // undefined means "the default", as when the key is absent.
      const r = make({ passStep: undefined });
      assert.equal(r.options.passStep, 0.5);
      r.delete();
    } finally {
      c.free();
    }
  });

// A skeleton given as arrays builds the same character as the file it was read from.
test('buildCharacterFromRig: arrays of a skeleton-only file give the file\'s character',
  { skip: !haveSharedData && 'no ../shared' }, async () => {
    const egomap = await loadEgomap();
    const path = join(sharedData, 'characters', 'rltonoli_target_skeleton.bvh');
    const asset = egomap.loadAsset(readBytes(path), '', 'skeleton.bvh');
    const file = egomap.buildCharacter(asset, { name: 'file' });
    const rig = {
      names: asset.jointNames,
      parents: asset.parents,
      restTranslations: Float32Array.from(asset.localTranslations),
      restRotations: Float32Array.from(asset.localRotations),
      restScales: Float32Array.from(asset.localScales),
    };
    const arrays = egomap.buildCharacterFromRig(rig, { name: 'file' });
    try {
      assert.equal(arrays.surfaceSource, file.surfaceSource);
      assert.equal(arrays.height, file.height);
      assert.equal(arrays.hipsHeight, file.hipsHeight);
      assert.deepEqual(arrays.capsuleRadii, file.capsuleRadii);
      assert.deepEqual(arrays.resolvedJoints, file.resolvedJoints);
      assert.throws(() => egomap.buildCharacterFromRig({ ...rig, parents: rig.parents.slice(1) }),
        /rig: \d+ parents for \d+ joints/);
      assert.throws(() => egomap.buildCharacterFromRig({ ...rig, restRotations: new Float32Array(3) }),
        /rig: rest needs 3 translation, 4 rotation/);
      assert.throws(() => egomap.buildCharacterFromRig({ ...rig, skinPositions: new Float32Array(6),
        skinJoints: new Int32Array(4), skinWeights: new Float32Array(8) }),
      /the skin needs 3 position, 4 joint and 4 weight values per vertex/);
      assert.throws(() => egomap.buildCharacterFromRig({}), /rig.names must be an array/);
    } finally {
      arrays.delete();
      file.delete();
      asset.delete();
    }
  });
