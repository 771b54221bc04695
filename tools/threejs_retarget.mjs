// three.js SkeletonUtils.retargetClip run in Node on egomap's inputs, for `egomap eval`
// (docs/RESULTS.md): what users of three.js do today, measured with egomap's metrics.
//
// usage: node tools/threejs_retarget.mjs REQUEST.json OUT.json
// REQUEST.json: {"source": path (.glb/.gltf/.bvh), "motion": path (clip file; = source if absent),
//                "target": path (.glb), "frames": N, "duration": seconds spanned by the N frames,
//                "sourceBones": {canonical: jointName}, "targetBones": {canonical: jointName}}
// OUT.json: {"frames": N, "bones": {targetJointName: {"rotation": [x,y,z,w,...],
//            "translation": [x,y,z,...] (hips only)}}}, local transforms of the target joints.
import fs from 'node:fs';
import path from 'node:path';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import * as SkeletonUtils from 'three/examples/jsm/utils/SkeletonUtils.js';

function fail(message) {
  process.stderr.write(`threejs_retarget: ${message}\n`);
  process.exit(1);
}

function loadGltf(file) {
  const bytes = fs.readFileSync(file);
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  return new Promise((resolve, reject) => {
    new GLTFLoader().parse(buffer, path.dirname(file) + '/', resolve, reject);
  });
}

// The character's skeleton and clips: BVH gives them directly; a glb's first skinned mesh.
async function loadCharacter(file) {
  if (file.toLowerCase().endsWith('.bvh')) {
    const result = new BVHLoader().parse(fs.readFileSync(file, 'utf8'));
    return { skeleton: result.skeleton, clips: [result.clip], mesh: null, bvh: true };
  }
  const gltf = await loadGltf(file);
  let mesh = null;
  gltf.scene.traverse((o) => { if (!mesh && o.isSkinnedMesh) mesh = o; });
  if (!mesh) fail(`${file}: no skinned mesh`);
  gltf.scene.updateMatrixWorld(true);
  return { skeleton: mesh.skeleton, clips: gltf.animations, mesh, bvh: false };
}

// Joint names as three.js stores them: GLTFLoader sanitizes node names, BVHLoader keeps them.
const sanitize = (name) => THREE.PropertyBinding.sanitizeNodeName(name);
const boneName = (character, name) => (character.bvh ? name : sanitize(name));

// Height of the hips above the lowest joint (the feet) in the skeleton's current pose: the
// hip-translation scale must not depend on where a file puts its origin (CMU cgspeed BVH has its
// hips at y = 0 at rest) nor on a degenerate rest (iClone BVH: near-zero offsets below the root).
function hipHeight(skeleton, hipName) {
  const bone = skeleton.bones.find((b) => b.name === hipName);
  if (!bone) return 0;
  for (const b of skeleton.bones) if (!b.parent || !b.parent.isBone) b.updateWorldMatrix(true, true);
  const position = new THREE.Vector3();
  let lowest = Infinity;
  for (const b of skeleton.bones) lowest = Math.min(lowest, position.setFromMatrixPosition(b.matrixWorld).y);
  return position.setFromMatrixPosition(bone.matrixWorld).y - lowest;
}

// The source's hip height on the first frame of the clip (mocap starts standing).
function firstFrameHipHeight(skeleton, clip, hipName) {
  const helper = new THREE.SkeletonHelper(skeleton.bones[0]);
  helper.skeleton = skeleton;
  const mixer = new THREE.AnimationMixer(helper);
  mixer.clipAction(clip).play();
  mixer.update(0);
  const height = hipHeight(skeleton, hipName);
  mixer.stopAllAction();
  mixer.uncacheRoot(helper);
  return height;
}

async function main() {
  const [requestPath, outPath] = process.argv.slice(2);
  if (!requestPath || !outPath) fail('usage: node threejs_retarget.mjs REQUEST.json OUT.json');
  const request = JSON.parse(fs.readFileSync(requestPath, 'utf8'));
  const source = await loadCharacter(request.source);
  const motion = request.motion && request.motion !== request.source
    ? await loadCharacter(request.motion) : source;
  const target = await loadCharacter(request.target);
  if (!target.mesh) fail('the target must be a skinned glTF');
  const clip = motion.clips[0];
  if (!clip) fail(`${request.motion || request.source}: no animation`);

  // Bone-name map target -> source from the humanoid mappings; the hips lead the position.
  const names = {};
  for (const [canonical, targetName] of Object.entries(request.targetBones)) {
    const sourceName = request.sourceBones[canonical];
    if (sourceName) names[sanitize(targetName)] = boneName(source, sourceName);
  }
  const hip = boneName(source, request.sourceBones.hips);
  const sourceHip = firstFrameHipHeight(source.skeleton, clip, hip);
  const targetHip = hipHeight(target.skeleton, sanitize(request.targetBones.hips));
  // retargetClip samples numFrames = round(duration * fps) frames evenly over [0, duration]. With
  // egomap's sampled span ((frames - 1) / its frame rate, which may pass the last key when eval
  // subsamples; keys hold their last value there, as egomap's SampleClip clamps) as the duration
  // and frames / duration as fps, it samples exactly egomap's frame times.
  const frames = request.frames;
  if (request.duration > 0) clip.duration = request.duration;
  const options = {
    names,
    hip,
    fps: clip.duration > 0 ? frames / clip.duration : 1,
    // The usual three.js practice: scale the hip translation by the ratio of hip heights.
    scale: sourceHip > 0 ? targetHip / sourceHip : 1,
  };
  const cpuStart = process.cpuUsage();
  const result = SkeletonUtils.retargetClip(target.mesh, source.skeleton, clip, options);
  const cpu = process.cpuUsage(cpuStart);

  const bones = {};
  for (const track of result.tracks) {
    const match = /^\.bones\[(.*)\]\.(quaternion|position)$/.exec(track.name);
    if (!match) continue;
    const entry = bones[match[1]] || (bones[match[1]] = {});
    entry[match[2] === 'quaternion' ? 'rotation' : 'translation'] = Array.from(track.values);
  }
  const out = {
    frames: result.tracks.length ? result.tracks[0].times.length : 0,
    cpuMilliseconds: (cpu.user + cpu.system) / 1000,
    bones,
  };
  fs.writeFileSync(outPath, JSON.stringify(out));
}

main().catch((e) => fail(e && e.stack ? e.stack : String(e)));
