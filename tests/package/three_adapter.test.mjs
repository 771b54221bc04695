// The three.js adapter of the npm package (packages/egomap/dist, built by scripts/build-npm) with
// three.js objects built in Node by GLTFLoader.parse (no WebGL). Checks that the adapter retargets
// like the file path of the WebAssembly API (same characters, same pose -> same target
// rotations), that Mixamo and Ready Player Me names under an Armature (Mixamo's scaled by 0.01),
// a SkinnedMesh given alone and a duck-typed VRM give the same result, and that retargetClip()
// makes a clip that replays update().
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const repoRoot = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
const dist = resolve(repoRoot, process.env.EGOMAP_NPM_DIST || 'packages/egomap/dist');
const { createEgomap, version } = await import(join(dist, 'index.js'));
const { ThreeRetargeter, ThreeCharacter, isVrm, vrmHumanoidMapping } =
  await import(join(dist, 'three.js'));
const egomap = await createEgomap();

const SOURCE = join(repoRoot, 'assets/characters/performer.glb');
const TARGET = join(repoRoot, 'assets/characters/child.glb');
const MOTION = join(repoRoot, 'assets/motions/clapping.glb');

function bytes(path) {
  const b = readFileSync(path);
  return new Uint8Array(b.buffer, b.byteOffset, b.byteLength);
}

function parseGltf(path) {
  const b = readFileSync(path);
  const buffer = b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength);
  return new Promise((ok, fail) => new GLTFLoader().parse(buffer, '', ok, fail));
}

// Poses a scene with clip at time t through three's own AnimationMixer.
function poseWith(scene, clip, t) {
  const mixer = new THREE.AnimationMixer(scene);
  mixer.clipAction(clip).play();
  mixer.setTime(t);
  scene.updateMatrixWorld(true);
  return mixer;
}

function boneByName(scene, name) {
  let found = null;
  scene.traverse((o) => { if (o.name === name) found = o; });
  assert.ok(found, `no object '${name}'`);
  return found;
}

// Rotation difference in radians.
function angle(a, b) {
  const d = Math.abs(a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w);
  return 2 * Math.acos(Math.min(1, d));
}

// The reference: the same frame through the file path (loadAsset of the .glb files).
function fileRetarget(motionGltf, t) {
  const sourceAsset = egomap.loadAsset(bytes(SOURCE), '', 'performer.glb');
  const targetAsset = egomap.loadAsset(bytes(TARGET), '', 'child.glb');
  const motion = egomap.loadAsset(bytes(MOTION), '', 'clapping.glb');
  const source = egomap.buildCharacter(sourceAsset, { name: 'source' });
  const target = egomap.buildCharacter(targetAsset, { name: 'target' });
  const clip = egomap.remapClip(motion, 0, source);
  const retargeter = egomap.createRetargeter(source, target, { debug: false });
  retargeter.sampleClip(clip, t);
  retargeter.retarget();
  const result = {};
  target.jointNames.forEach((name, j) => {
    result[name] = new THREE.Quaternion().fromArray(retargeter.targetLocalRotations, 4 * j);
  });
  result.__hips = Array.from(retargeter.targetRootTranslation);
  result.__height = target.height;
  for (const o of [retargeter, clip, source, target, sourceAsset, targetAsset, motion]) o.delete();
  return result;
}

const HUMAN = ['hips', 'spine', 'chest', 'neck', 'head', 'leftUpperArm', 'leftLowerArm',
  'leftHand', 'rightUpperArm', 'rightLowerArm', 'rightHand', 'leftUpperLeg', 'leftLowerLeg',
  'rightUpperLeg', 'rightLowerLeg'];
const T = 1.3;  // a time where the hands are together in clapping

// Compares the adapter's target bones (found through `boneOf(canonical name)`) with the file path.
function assertMatches(reference, boneOf, hipsScale = 1) {
  for (const bone of HUMAN) {
    const o = boneOf(bone);
    const d = angle(o.quaternion, reference[bone]);
    assert.ok(d < 2e-3, `${bone}: adapter and file path differ by ${d} rad`);
  }
  const hips = boneOf('hips').position;
  for (let a = 0; a < 3; a++) {
    assert.ok(Math.abs(hips.getComponent(a) * hipsScale - reference.__hips[a]) < 1e-3,
      `hips translation ${hips.toArray()} vs ${reference.__hips}`);
  }
}

test('package version is the CMake project version', () => {
  const cmake = readFileSync(join(repoRoot, 'CMakeLists.txt'), 'utf8');
  const match = /project\(egomap VERSION ([0-9.]+)/.exec(cmake);
  assert.equal(version, match[1]);
  const pkg = JSON.parse(readFileSync(join(repoRoot, 'packages/egomap/package.json'), 'utf8'));
  assert.equal(pkg.version, match[1]);
});

test('three.js scenes retarget like the files', async () => {
  const [source, target, motion] = await Promise.all([parseGltf(SOURCE), parseGltf(TARGET),
    parseGltf(MOTION)]);
  const reference = fileRetarget(motion, T);
  const retargeter = new ThreeRetargeter(egomap, source.scene, target.scene);
  try {
    assert.equal(retargeter.target.character.surfaceSource, 'skin');
    assert.ok(Math.abs(retargeter.target.character.height - reference.__height) < 1e-3,
      `height ${retargeter.target.character.height} vs ${reference.__height}`);
    poseWith(source.scene, motion.animations[0], T);
    retargeter.update();
    assertMatches(reference, (bone) => boneByName(target.scene, bone));
    // The hands touch in the source at this time: the metrics see a contact.
    assert.ok(retargeter.contactMetrics().contactCount > 0);
  } finally {
    retargeter.dispose();
  }
});

// Mixamo and Ready Player Me bone names (RPM uses Mixamo's without the prefix) of the canonical
// bones of the shipped characters.
const MIXAMO_NAMES = {
  hips: 'Hips', spine: 'Spine', chest: 'Spine1', upperChest: 'Spine2', neck: 'Neck', head: 'Head',
  leftShoulder: 'LeftShoulder', leftUpperArm: 'LeftArm', leftLowerArm: 'LeftForeArm',
  leftHand: 'LeftHand', rightShoulder: 'RightShoulder', rightUpperArm: 'RightArm',
  rightLowerArm: 'RightForeArm', rightHand: 'RightHand', leftUpperLeg: 'LeftUpLeg',
  leftLowerLeg: 'LeftLeg', leftFoot: 'LeftFoot', leftToes: 'LeftToeBase',
  rightUpperLeg: 'RightUpLeg', rightLowerLeg: 'RightLeg', rightFoot: 'RightFoot',
  rightToes: 'RightToeBase',
};

// Puts the bones under an "Armature" group scaled by `scale` (positions divided by it, so the
// world pose is unchanged) and renames them prefix + Mixamo name, as a Mixamo (prefix
// 'mixamorig', scale 0.01, centimetres) or Ready Player Me (no prefix, scale 1) export loads.
function mixamoize(scene, prefix, scale) {
  const armature = new THREE.Group();
  armature.name = 'Armature';
  armature.scale.setScalar(scale);
  const hips = boneByName(scene, 'hips');
  const parent = hips.parent;
  parent.remove(hips);
  armature.add(hips);
  parent.add(armature);
  hips.traverse((o) => {
    if (!o.isBone) return;
    o.position.divideScalar(scale);
    assert.ok(MIXAMO_NAMES[o.name], `no Mixamo name for ${o.name}`);
    o.name = prefix + MIXAMO_NAMES[o.name];
  });
  // The skinned meshes keep their bind: boneInverses are world-space, recomputed for the moved
  // bones (same world matrices, so the same values up to rounding).
  scene.updateMatrixWorld(true);
  scene.traverse((o) => { if (o.isSkinnedMesh) o.skeleton.calculateInverses(); });
  return scene;
}

for (const [rig, prefix, scale] of [['Mixamo', 'mixamorig', 0.01], ['Ready Player Me', '', 1]]) {
  test(`${rig} names under an Armature (scale ${scale}), and a SkinnedMesh given alone`,
    async () => {
      const [source, target, motion] = await Promise.all([parseGltf(SOURCE), parseGltf(TARGET),
        parseGltf(MOTION)]);
      const reference = fileRetarget(motion, T);
      mixamoize(target.scene, prefix, scale);
      const nameOf = (bone) => prefix + MIXAMO_NAMES[bone];
      const retargeter = new ThreeRetargeter(egomap, source.scene, target.scene);
      try {
        const humanoid = retargeter.target.character.humanoid;
        for (const bone of HUMAN) {
          assert.equal(retargeter.target.character.jointNames[humanoid[bone]], nameOf(bone));
        }
        poseWith(source.scene, motion.animations[0], T);
        retargeter.update();
        // With the Armature's 0.01 scale the hips translation is in centimetres.
        assertMatches(reference, (bone) => boneByName(target.scene, nameOf(bone)), scale);
      } finally {
        retargeter.dispose();
      }
      // One SkinnedMesh given alone: its bones and the Armature above them make the rig; only
      // that mesh's skin calibrates (a part of the body), so the pose is close to the above.
      let skinned = null;
      target.scene.traverse((o) => { if (o.isSkinnedMesh && !skinned) skinned = o; });
      const alone = new ThreeRetargeter(egomap, source.scene, skinned);
      try {
        assert.equal(alone.target.character.surfaceSource, 'skin');
        assert.ok(alone.target.character.jointNames.includes('Armature'));
        alone.update();
        const hips = boneByName(target.scene, nameOf('hips')).position;
        assert.ok(Math.abs(hips.y * scale - reference.__hips[1]) < 0.05, `hips ${hips.toArray()}`);
      } finally {
        alone.dispose();
      }
    });
}

test('a duck-typed VRM target uses its humanoid bone map', async () => {
  const [source, target, motion] = await Promise.all([parseGltf(SOURCE), parseGltf(TARGET),
    parseGltf(MOTION)]);
  const reference = fileRetarget(motion, T);
  // Names no name search can map: only the VRM humanoid says which bone is which.
  const rawBones = {};
  let k = 0;
  target.scene.traverse((o) => {
    if (o.isBone) {
      rawBones[o.name] = o;
      o.name = `J_${String(k++).padStart(2, '0')}`;
    }
  });
  const vrm = {
    scene: target.scene,
    humanoid: { getRawBoneNode: (name) => rawBones[name] || null },
  };
  assert.ok(isVrm(vrm));
  assert.equal(vrmHumanoidMapping(vrm).leftHand, rawBones.leftHand.name);
  assert.throws(() => new ThreeCharacter(egomap, target.scene), /humanoid|missing|map/i);
  const retargeter = new ThreeRetargeter(egomap, source.scene, vrm);
  try {
    assert.equal(retargeter.target.boneObject('leftHand'), rawBones.leftHand);
    poseWith(source.scene, motion.animations[0], T);
    retargeter.update();
    assertMatches(reference, (bone) => rawBones[bone]);
  } finally {
    retargeter.dispose();
  }
  // humanBones form (three-vrm's VRMHumanoid.humanBones) as the source.
  const vrmSource = { scene: target.scene, humanoid: { humanBones: Object.fromEntries(
    Object.entries(rawBones).map(([name, node]) => [name, { node }])) } };
  const back = new ThreeRetargeter(egomap, vrmSource, source.scene);
  try {
    assert.equal(back.source.boneObject('hips'), rawBones.hips);
    back.update();
  } finally {
    back.dispose();
  }
});

test('retargetClip makes a clip on the target bones that replays update()', async () => {
  const [source, target, motion] = await Promise.all([parseGltf(SOURCE), parseGltf(TARGET),
    parseGltf(MOTION)]);
  const retargeter = new ThreeRetargeter(egomap, source.scene, target.scene);
  try {
    const clip = retargeter.retargetClip(motion.animations[0], { fps: 30 });
    assert.ok(clip instanceof THREE.AnimationClip);
    assert.ok(Math.abs(clip.duration - motion.animations[0].duration) < 1e-6);
    const names = new Set(clip.tracks.map((t) => t.name));
    assert.ok(names.has('leftLowerArm.quaternion') && names.has('hips.position'), [...names]);
    // At a key time the clip equals update() on the source posed at that time. The core keeps
    // some state from frame to frame (plane relaxation), so the reference retargeter sees the
    // same frames in the same order.
    const reference = new ThreeRetargeter(egomap, source.scene, target.scene);
    const frame = 40;
    const mixer = poseWith(source.scene, motion.animations[0], 0);
    for (let f = 0; f <= frame; f++) {
      mixer.setTime(f / 30);
      reference.update();
    }
    reference.dispose();
    const expected = {};
    for (const bone of HUMAN) expected[bone] = boneByName(target.scene, bone).quaternion.clone();
    const copy = target.scene.clone(true);
    poseWith(copy, clip, frame / 30);
    for (const bone of HUMAN) {
      const d = angle(boneByName(copy, bone).quaternion, expected[bone]);
      assert.ok(d < 2e-3, `${bone}: clip and update() differ by ${d} rad`);
    }
    // The clip starts from a fresh temporal state: the same clip again (after a clip at another
    // rate and a live update) is the same, value for value.
    retargeter.retargetClip(motion.animations[0], { fps: 60 });
    retargeter.update(1 / 60);
    const again = retargeter.retargetClip(motion.animations[0], { fps: 30 });
    assert.equal(again.tracks.length, clip.tracks.length);
    clip.tracks.forEach((track, k) => {
      assert.deepEqual(Array.from(again.tracks[k].values), Array.from(track.values), track.name);
    });
    assert.throws(() => retargeter.retargetClip(new THREE.AnimationClip('none', 1, [])),
      /no track/);
  } finally {
    retargeter.dispose();
  }
});

test('a rig without bones is refused with a clear message', () => {
  const group = new THREE.Group();
  group.name = 'empty';
  group.add(new THREE.Mesh());
  assert.throws(() => new ThreeCharacter(egomap, group), /'empty' has no bones/);
  assert.throws(() => new ThreeCharacter(egomap, {}), /expected a THREE.Object3D/);
});

test('rigArrays: repeated and empty names are made unique, the meshes become one skin',
  async () => {
    const { rigArrays } = await import(join(dist, 'three.js'));
    const target = await parseGltf(TARGET);
    boneByName(target.scene, 'leftToes').name = 'toe';
    boneByName(target.scene, 'rightToes').name = 'toe';
    boneByName(target.scene, 'upperChest').name = '';
    let vertexCount = 0;
    let boneCount = 0;
    target.scene.traverse((o) => {
      if (o.isSkinnedMesh) vertexCount += o.geometry.getAttribute('position').count;
      boneCount += o.isBone ? 1 : 0;
    });
    const rig = rigArrays(target.scene);
    assert.equal(rig.names.length, boneCount);
    assert.equal(rig.skinPositions.length, 3 * vertexCount);
    assert.equal(rig.skinJoints.length, 4 * vertexCount);
    assert.equal(rig.skinTriangles.length % 3, 0);
    const names = rig.names;
    assert.equal(new Set(names).size, names.length);
    assert.ok(names.includes('toe') && names.includes('toe_1'), names.join(' '));
    assert.ok(names.some((n) => /^joint_\d+$/.test(n)), names.join(' '));
    for (let i = 0; i < rig.parents.length; i++) assert.ok(rig.parents[i] < i);
    // The rig is in metres in the root's frame: the child stands 1.2 m tall.
    const character = egomap.buildCharacterFromRig(rig, { name: 'rig' });
    assert.ok(Math.abs(character.height - 1.2) < 0.01, `height ${character.height}`);
    character.delete();
  });

// The adapter builds its characters from arrays (buildCharacterFromRig): the same skin
// calibration as the file, to float rounding of three.js's own skinning.
test('a three.js rig calibrates as its file does', async () => {
  for (const path of [SOURCE, TARGET]) {
    const gltf = await parseGltf(path);
    const three = new ThreeCharacter(egomap, gltf.scene, { name: 'x' });
    const asset = egomap.loadAsset(bytes(path), '', path);
    const file = egomap.buildCharacter(asset, { name: 'x' });
    try {
      assert.equal(three.character.surfaceSource, 'skin');
      assert.equal(three.character.surfaceSource, file.surfaceSource);
      assert.ok(Math.abs(three.character.height - file.height) < 1e-5, path);
      assert.ok(Math.abs(three.character.hipsHeight - file.hipsHeight) < 1e-5, path);
      for (let c = 0; c < file.capsuleRadii.length; c++) {
        assert.ok(Math.abs(three.character.capsuleRadii[c] - file.capsuleRadii[c]) < 1e-5,
          `${path}: capsule ${c}: ${three.character.capsuleRadii[c]} vs ${file.capsuleRadii[c]}`);
      }
      // Joint j of the character is the rig's object j.
      three.objects.forEach((o, j) => assert.equal(three.character.jointNames[j], o.name));
    } finally {
      three.dispose();
      file.delete();
      asset.delete();
    }
  }
});

// A rig of plain nodes (rigid meshes, no skin: GLTFLoader makes no Bones, as for a VRM built of
// rigid parts) is rigged by the objects its mapping names: the same skeleton as the bones give.
test('a rig of plain Object3D nodes is taken from its mapping', async () => {
  const gltf = await parseGltf(TARGET);
  const boned = new ThreeCharacter(egomap, gltf.scene, { name: 'bones' });
  // The same hierarchy of the bones as plain Object3Ds, without a mesh.
  const copy = (bone) => {
    const node = new THREE.Object3D();
    node.name = bone.name;
    node.position.copy(bone.position);
    node.quaternion.copy(bone.quaternion);
    node.scale.copy(bone.scale);
    for (const child of bone.children) if (child.isBone) node.add(copy(child));
    return node;
  };
  const root = new THREE.Group();
  root.name = 'plain';
  for (const o of boned.objects) if (o.isBone && !(o.parent && o.parent.isBone)) root.add(copy(o));
  const mapping = {};
  for (const [bone, joint] of Object.entries(boned.character.humanoid)) {
    mapping[bone] = boned.character.jointNames[joint];
  }
  assert.throws(() => new ThreeCharacter(egomap, root), /'plain' has no bones/);
  const plain = new ThreeCharacter(egomap, root, { name: 'plain', mapping });
  try {
    assert.equal(plain.character.surfaceSource, 'bones');
    for (const [bone, joint] of Object.entries(plain.character.humanoid)) {
      assert.equal(plain.character.jointNames[joint], mapping[bone], bone);
    }
    assert.ok(Math.abs(plain.character.hipsHeight - boned.character.hipsHeight) < 1e-5);
  } finally {
    plain.dispose();
    boned.dispose();
  }
});

// The adapter's download is the CLI's document: egomap retarget on the files with the
// retargeter's options, the same bytes as Egomap.retargetFiles with those options.
test('exportFiles writes what retargetFiles writes with the retargeter\'s options', async () => {
  const [source, target] = await Promise.all([parseGltf(SOURCE), parseGltf(TARGET)]);
  const retargeter = new ThreeRetargeter(egomap, source.scene, target.scene,
    { mode: 'baseline', passes: 1 });
  try {
    const files = { source: { name: 'performer.glb', bytes: bytes(SOURCE) },
      target: { name: 'child.glb', bytes: bytes(TARGET) },
      motion: { name: 'clapping.glb', bytes: bytes(MOTION) } };
    for (const format of ['glb', 'vrma', 'bvh']) {
      const got = retargeter.exportFiles(files, format);
      const want = egomap.retargetFiles({ ...files, format,
        options: { mode: 'baseline', passes: 1 } });
      assert.ok(Buffer.from(got.bytes).equals(Buffer.from(want.bytes)), format);
    }
    // A different mode is a different document: the options are really passed.
    const egocentric = egomap.retargetFiles({ ...files, format: 'bvh' });
    assert.ok(!Buffer.from(retargeter.exportFiles(files, 'bvh').bytes)
      .equals(Buffer.from(egocentric.bytes)));
  } finally {
    retargeter.dispose();
  }
});

test('ThreeRetargeter passes every core option, and only known ones', async () => {
  const [source, target] = await Promise.all([parseGltf(SOURCE), parseGltf(TARGET)]);
  // Booleans flipped from their defaults; `paper` on its own below (it turns the extensions off,
  // and the retargeter holds the options in effect).
  const defaults = egomap.defaultOptions();
  const flipped = (names) => Object.fromEntries(names.map((n) => [n, !defaults[n]]));
  const changed = { epsilon: 0.002, passes: 1, passStep: 1, importanceCutoff: 0,
    mode: 'baseline', debug: true,
    ...flipped(['usePlanes', 'surfaceGap', 'trunkClearance', 'contactAnchor', 'armPair',
      'handPair', 'effectorExtent', 'footPlanting', 'legsFollowSource', 'reachLean']) };
  assert.deepEqual([...Object.keys(changed), 'paper'].sort(),
    egomap.optionInfos.map((o) => o.name).sort());
  const paper = new ThreeRetargeter(egomap, source.scene, target.scene, { paper: true });
  try {
    assert.equal(paper.retargeter.options.paper, true);
    assert.equal(paper.retargeter.options.passes, 1);
  } finally {
    paper.dispose();
  }
  const retargeter = new ThreeRetargeter(egomap, source.scene, target.scene, changed);
  try {
    const got = retargeter.retargeter.options;
    for (const [name, value] of Object.entries(changed)) {
      if (typeof value === 'number') assert.ok(Math.abs(got[name] - value) < 1e-7, name);
      else assert.equal(got[name], value, name);
    }
    assert.equal(retargeter.retargeter.debugEnabled, true);
  } finally {
    retargeter.dispose();
  }
  const plain = new ThreeRetargeter(egomap, source.scene, target.scene);
  try {
    assert.deepEqual(plain.retargeter.options, egomap.defaultOptions());
  } finally {
    plain.dispose();
  }
  assert.throws(() => new ThreeRetargeter(egomap, source.scene, target.scene, { passes: 9 }),
    /passes must be 1 to 4/);
});

test('updateFromClip poses the source from an egomap clip and retargets like the file path',
  async () => {
    const [source, target, motion] = await Promise.all([parseGltf(SOURCE), parseGltf(TARGET),
      parseGltf(MOTION)]);
    const reference = fileRetarget(motion, T);
    const retargeter = new ThreeRetargeter(egomap, source.scene, target.scene);
    const motionAsset = egomap.loadAsset(bytes(MOTION), '', 'clapping.glb');
    const clip = egomap.remapClip(motionAsset, 0, retargeter.source.character);
    try {
      retargeter.updateFromClip(clip, T);
      assertMatches(reference, (bone) => boneByName(target.scene, bone));
      // The contacts are measured on the rigs' own skins (the rig's one-skin asset), not on the
      // crude surface: at 1.8 s of clapping the performer's palms are within 1 cm on its skin.
      retargeter.updateFromClip(clip, 1.8);
      const skin = retargeter.contactMetrics().skin;
      assert.equal(skin.sourceIsSkin, true);
      assert.equal(skin.targetIsSkin, true);
      assert.ok(skin.measured > 0, JSON.stringify(skin));
      retargeter.updateFromClip(clip, T);
      // The source bones hold the sampled pose: the same as three's mixer at that time.
      const posed = (await parseGltf(SOURCE)).scene;
      poseWith(posed, motion.animations[0], T);
      for (const bone of HUMAN) {
        const d = angle(boneByName(source.scene, bone).quaternion,
          boneByName(posed, bone).quaternion);
        assert.ok(d < 1e-3, `${bone}: source pose differs by ${d} rad`);
      }
    } finally {
      clip.delete();
      motionAsset.delete();
      retargeter.dispose();
    }
  });
