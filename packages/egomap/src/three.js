// egomap for three.js: builds egomap characters from three.js objects (as GLTFLoader loads them,
// Mixamo, Ready Player Me or VRM rigs) and writes the retargeted pose into the target's bones.
// Types in three.d.ts; guide in ../README.md and docs/api-js.md.
//
// How a three.js rig becomes an egomap character (docs/packaging.md): the bones and the objects
// between the given root and the bones (e.g. Mixamo's scaled "Armature") become the joints, in
// the root's own frame, and every SkinnedMesh is skinned into the current pose (that pose
// becomes the bind pose). Egomap.buildCharacterFromRig() takes those arrays and maps and
// calibrates them exactly as it would a file holding the same rig.
import {
  AnimationClip,
  Matrix4,
  PropertyBinding,
  Quaternion,
  QuaternionKeyframeTrack,
  Vector3,
  VectorKeyframeTrack,
} from 'three';

/** True for a @pixiv/three-vrm VRM (duck-typed: no dependency on the package). */
export function isVrm(object) {
  return !!(object && object.humanoid && object.scene &&
    (typeof object.humanoid.getRawBoneNode === 'function' || object.humanoid.humanBones));
}

/**
 * The humanoid bone map of a VRM as an egomap user mapping (VRM 1.0 bone name -> node name).
 * `nameOf` turns a node into the joint name used for it (default: its name).
 */
export function vrmHumanoidMapping(vrm, nameOf = (node) => node.name) {
  const mapping = {};
  for (const [bone, node] of vrmBoneNodes(vrm)) mapping[bone] = nameOf(node);
  return mapping;
}

// [VRM bone name, raw bone node] of every bone the VRM has (getRawBoneNode, else humanBones).
function vrmBoneNodes(vrm) {
  const humanoid = vrm.humanoid;
  const bones = humanoid.humanBones || {};
  const names = new Set([...VRM_BONE_NAMES, ...Object.keys(bones)]);
  const list = [];
  for (const name of names) {
    let node = null;
    if (typeof humanoid.getRawBoneNode === 'function') node = humanoid.getRawBoneNode(name);
    if (!node && bones[name]) node = bones[name].node || null;
    if (node && node.isObject3D) list.push([name, node]);
  }
  return list;
}

// VRM 1.0 humanoid bone names (the VRMC_vrm specification), for VRMs whose humanoid does not
// list humanBones.
const VRM_BONE_NAMES = [
  'hips', 'spine', 'chest', 'upperChest', 'neck', 'head', 'leftEye', 'rightEye', 'jaw',
  'leftUpperLeg', 'leftLowerLeg', 'leftFoot', 'leftToes', 'rightUpperLeg', 'rightLowerLeg',
  'rightFoot', 'rightToes', 'leftShoulder', 'leftUpperArm', 'leftLowerArm', 'leftHand',
  'rightShoulder', 'rightUpperArm', 'rightLowerArm', 'rightHand',
];

// ---------------------------------------------------------------------------------------------
// Rig capture: which objects are joints, in which frame.

function skinnedMeshesOf(object) {
  const meshes = [];
  if (object.isSkinnedMesh) {
    meshes.push(object);
  } else {
    object.traverse((o) => { if (o.isSkinnedMesh && o.skeleton) meshes.push(o); });
  }
  return meshes;
}

function ancestors(object) {
  const list = [];
  for (let o = object; o; o = o.parent) list.push(o);
  return list;
}

function lowestCommonAncestor(objects) {
  let common = ancestors(objects[0]);
  for (let i = 1; i < objects.length; i++) {
    const set = new Set(ancestors(objects[i]));
    common = common.filter((o) => set.has(o));
  }
  return common.length ? common[0] : null;
}

/**
 * Collects the rig under `input` (an Object3D root, a SkinnedMesh or a VRM): the frame object
 * (joints are expressed in its space), the joint objects in parent-first order with their parent
 * index, and the skinned meshes.
 */
function captureRig(input, mapping) {
  const vrm = isVrm(input) ? input : null;
  const object = vrm ? vrm.scene : input;
  if (!object || !object.isObject3D) {
    throw new TypeError('egomap/three: expected a THREE.Object3D, THREE.SkinnedMesh or VRM');
  }
  const meshes = skinnedMeshesOf(object);
  const bones = new Set();
  for (const mesh of meshes) for (const bone of mesh.skeleton.bones) if (bone) bones.add(bone);
  if (!bones.size) object.traverse((o) => { if (o.isBone) bones.add(o); });
  if (vrm) {
    for (const [, node] of vrmBoneNodes(vrm)) bones.add(node);
  }
  // A rig of plain nodes (rigid meshes, no skin: GLTFLoader makes Bones only of skin joints):
  // the objects the mapping names are its joints.
  if (!bones.size && mapping) {
    const wanted = new Set(Object.values(mapping));
    object.traverse((o) => { if (o !== object && wanted.has(o.name)) bones.add(o); });
  }
  if (!bones.size) {
    throw new Error(`egomap/three: '${object.name || object.type}' has no bones ` +
      '(no SkinnedMesh with a skeleton, no THREE.Bone below it and no object the mapping names)');
  }
  // The frame: the given root, or for a SkinnedMesh given alone the object above both the mesh
  // and its bones (so a scaled Mixamo "Armature" between them stays part of the rig).
  let frame = object;
  if (object.isSkinnedMesh) {
    const common = lowestCommonAncestor([object, ...bones]);
    frame = common ? (common.parent || common) : object;
  }
  // Needed objects: the bones and everything between them and the frame.
  const needed = new Set();
  for (const bone of bones) {
    for (let o = bone; o && o !== frame && !needed.has(o); o = o.parent) needed.add(o);
  }
  // Parent-first order with an explicit stack (no recursion on the input's depth).
  const joints = [];
  const parents = [];
  const indexOf = new Map();
  const roots = [...needed].filter((o) => !o.parent || o.parent === frame || !needed.has(o.parent));
  const stack = roots.reverse().map((o) => [o, -1]);
  while (stack.length) {
    const [o, parent] = stack.pop();
    const index = joints.length;
    indexOf.set(o, index);
    joints.push(o);
    parents.push(parent);
    for (let c = o.children.length - 1; c >= 0; c--) {
      if (needed.has(o.children[c]) && !indexOf.has(o.children[c])) {
        stack.push([o.children[c], index]);
      }
    }
  }
  // Unique, non-empty joint names (three.js allows repeats; egomap maps by name).
  const names = [];
  const used = new Set();
  joints.forEach((o, i) => {
    let name = o.name || `joint_${i}`;
    if (used.has(name)) {
      let k = 1;
      while (used.has(`${name}_${k}`)) k++;
      name = `${name}_${k}`;
    }
    used.add(name);
    names.push(name);
  });
  // Scales are folded into the translations below them (the core reads bone lengths from local
  // translations, so a Mixamo "Armature" scaled by 0.01 must not leave them in centimetres):
  // parentScale[j] = product of the (mean absolute) scales of j's ancestors in the rig.
  const meanScale = (o) => (Math.abs(o.scale.x) + Math.abs(o.scale.y) + Math.abs(o.scale.z)) / 3;
  const parentScale = new Float64Array(joints.length);
  const ownScale = new Float64Array(joints.length);
  joints.forEach((o, i) => {
    parentScale[i] = parents[i] < 0 ? 1 : ownScale[parents[i]];
    ownScale[i] = parentScale[i] * meanScale(o);
  });
  return { vrm, object, frame, joints, parents, names, indexOf, meshes, parentScale };
}

// ---------------------------------------------------------------------------------------------
// The rig as arrays (Egomap.buildCharacterFromRig).

/**
 * The arrays of a rig (see captureRig): the joints' local TRS in the frame's space with scales
 * folded into translations, and every skinned mesh skinned into the current pose (which becomes
 * the bind pose), as one skin whose joint indices are rig joints.
 */
function rigToArrays(rig) {
  const { frame, joints, parents, names, indexOf, meshes, parentScale } = rig;
  frame.updateWorldMatrix(true, true);
  const frameInverse = new Matrix4().copy(frame.matrixWorld).invert();
  const n = joints.length;
  const restTranslations = new Float32Array(3 * n);
  const restRotations = new Float32Array(4 * n);
  joints.forEach((o, i) => {
    for (let a = 0; a < 3; a++) restTranslations[3 * i + a] = o.position.getComponent(a) * parentScale[i];
    o.quaternion.toArray(restRotations, 4 * i);
  });
  // Count the vertices first so the skin arrays are allocated once.
  const usable = [];
  let vertexCount = 0;
  let indexCount = 0;
  for (const mesh of meshes) {
    const geometry = mesh.geometry;
    const position = geometry.getAttribute('position');
    if (!position || !geometry.getAttribute('skinIndex') || !geometry.getAttribute('skinWeight')) {
      continue;
    }
    if (!mesh.skeleton.bones.some((bone) => bone && indexOf.has(bone))) continue;
    usable.push(mesh);
    vertexCount += position.count;
    const index = geometry.getIndex();
    indexCount += index ? index.count - (index.count % 3) : position.count - (position.count % 3);
  }
  const skinPositions = new Float32Array(3 * vertexCount);
  const skinJoints = new Int32Array(4 * vertexCount).fill(-1);
  const skinWeights = new Float32Array(4 * vertexCount);
  const skinTriangles = new Uint32Array(indexCount);
  const bound = [];
  const boundSet = new Set();
  const boneMatrix = new Matrix4();
  const vertex = new Vector3();
  const skinned = new Vector3();
  const accumulated = new Vector3();
  let base = 0;
  let triangleAt = 0;
  for (const mesh of usable) {
    const geometry = mesh.geometry;
    const position = geometry.getAttribute('position');
    const skinIndex = geometry.getAttribute('skinIndex');
    const skinWeight = geometry.getAttribute('skinWeight');
    const bones = mesh.skeleton.bones;
    // Rig joint of each skeleton bone (-1 when the bone is not part of the rig).
    const jointOfBone = bones.map((bone) => (bone && indexOf.has(bone) ? indexOf.get(bone) : -1));
    let firstJoint = -1;
    for (const joint of jointOfBone) {
      if (joint < 0) continue;
      if (firstJoint < 0) firstJoint = joint;
      if (!boundSet.has(joint)) {
        boundSet.add(joint);
        bound.push(joint);
      }
    }
    // Vertex in the frame at the current pose (three.js skinning: bone * boneInverse * bind).
    mesh.updateWorldMatrix(true, false);
    const boneFrame = bones.map((bone, b) => {
      const matrix = new Matrix4();
      if (!bone) return matrix;
      return matrix.multiplyMatrices(frameInverse, bone.matrixWorld)
        .multiply(mesh.skeleton.boneInverses[b]).multiply(mesh.bindMatrix);
    });
    const count = position.count;
    for (let v = 0; v < count; v++) {
      const at = base + v;
      vertex.fromBufferAttribute(position, v);
      accumulated.set(0, 0, 0);
      let total = 0;
      for (let k = 0; k < 4; k++) {
        const b = skinIndex.getComponent(v, k);
        const w = skinWeight.getComponent(v, k);
        if (!(w > 0) || b >= bones.length || jointOfBone[b] < 0) continue;
        boneMatrix.copy(boneFrame[b]);
        skinned.copy(vertex).applyMatrix4(boneMatrix);
        accumulated.addScaledVector(skinned, w);
        skinJoints[4 * at + k] = jointOfBone[b];
        skinWeights[4 * at + k] = w;
        total += w;
      }
      if (total > 0) {
        accumulated.multiplyScalar(1 / total);
        for (let k = 0; k < 4; k++) skinWeights[4 * at + k] /= total;
      } else {
        // Not bound to any rig bone: keep it rigid with the mesh's first rig joint.
        accumulated.copy(vertex).applyMatrix4(mesh.bindMatrix).applyMatrix4(frameInverse);
        skinJoints[4 * at] = firstJoint;
        skinWeights[4 * at] = 1;
      }
      skinPositions[3 * at] = accumulated.x;
      skinPositions[3 * at + 1] = accumulated.y;
      skinPositions[3 * at + 2] = accumulated.z;
    }
    const index = geometry.getIndex();
    const indices = index ? index.count - (index.count % 3) : count - (count % 3);
    for (let i = 0; i < indices; i++) skinTriangles[triangleAt++] = base + (index ? index.getX(i) : i);
    base += count;
  }
  return { names, parents: Int32Array.from(parents), restTranslations, restRotations,
    skinPositions, skinJoints, skinWeights, skinTriangles, skinBoundJoints: Int32Array.from(bound) };
}

/**
 * The arrays the adapter hands to Egomap.buildCharacterFromRig for a three.js rig: joint names
 * (made unique), parents, local rest TRS in metres, and the skinned meshes in the current pose.
 * mapping (canonical bone -> object name) rigs plain Object3D nodes when there are no bones.
 */
export function rigArrays(input, mapping) {
  return rigToArrays(captureRig(input, mapping));
}

// ---------------------------------------------------------------------------------------------
// Characters and the retargeter.

/** An egomap character built from a three.js rig, with the rig's objects per joint. */
export class ThreeCharacter {
  /**
   * egomap: the object from createEgomap(); input: Object3D root, SkinnedMesh or VRM.
   * options: {name, mapping, measurements} as Egomap.buildCharacter (mapping: canonical bone ->
   * three.js object name; a VRM's humanoid bone map is used when none is given).
   */
  constructor(egomap, input, options = {}) {
    const rig = captureRig(input, options.mapping);
    this.rig = rig;
    this.object = rig.object;
    this.vrm = rig.vrm;
    let mapping = options.mapping;
    if (!mapping && rig.vrm) {
      const nameOf = (node) => rig.names[rig.indexOf.get(node)] ?? node.name;
      mapping = vrmHumanoidMapping(rig.vrm, nameOf);
    }
    const name = options.name || rig.object.name || 'three';
    this.character = egomap.buildCharacterFromRig(rigToArrays(rig), { name, mapping,
      measurements: options.measurements });
    // Joint j of the character is rig joint j.
    const n = this.character.jointCount;
    this.objects = rig.joints.slice(0, n);
    // Joints the adapter writes on a target: bones and humanoid-mapped joints (never the meshes
    // or the plain groups above the skeleton).
    const mapped = new Set(Object.values(this.character.resolvedJoints));
    this.driven = [];
    for (let j = 0; j < n; j++) {
      const o = this.objects[j];
      if (o && (o.isBone || mapped.has(j))) this.driven.push(j);
    }
    this.rootJoint = this.character.resolvedJoints.hips ?? -1;
    // Factor from the object's local translation to the character's (see parentScale).
    this.translationScale = new Float32Array(n).fill(1);
    for (let j = 0; j < n; j++) this.translationScale[j] = rig.parentScale[j];
    // The rest pose, for clip sampling (tracks override it).
    this.restRotations = new Float32Array(4 * n);
    this.restTranslations = new Float32Array(3 * n);
    for (let j = 0; j < n; j++) {
      const o = this.objects[j];
      if (!o) continue;
      o.quaternion.toArray(this.restRotations, 4 * j);
      for (let a = 0; a < 3; a++) {
        this.restTranslations[3 * j + a] = o.position.getComponent(a) * this.translationScale[j];
      }
    }
  }

  /** The three.js object of humanoid bone `bone` (VRM 1.0 name), or null. */
  boneObject(bone) {
    const j = this.character.resolvedJoints[bone];
    return j === undefined ? null : this.objects[j];
  }

  /**
   * Writes a pose given in the character's terms (local rotations x y z w and translations per
   * joint, e.g. a Retargeter's views) into the rig's objects: the inverse of what update() reads.
   */
  setPose(localRotations, localTranslations) {
    const objects = this.objects;
    for (let j = 0; j < objects.length; j++) {
      const o = objects[j];
      if (!o) continue;
      o.quaternion.fromArray(localRotations, 4 * j);
      if (localTranslations) {
        o.position.fromArray(localTranslations, 3 * j).divideScalar(this.translationScale[j]);
      }
    }
  }

  dispose() {
    this.character?.delete();
    this.character = null;
  }
}

/**
 * Retargets a three.js source rig onto a three.js target rig every frame.
 *
 *   const retargeter = new ThreeRetargeter(egomap, sourceGltf.scene, targetGltf.scene);
 *   // each frame, after the source was animated (mixer.update / vrm.update):
 *   retargeter.update();
 */
export class ThreeRetargeter {
  /**
   * source, target: Object3D roots, SkinnedMeshes, VRMs, or ThreeCharacter objects.
   * options: {sourceMapping, targetMapping, sourceMeasurements, targetMeasurements,
   *           writeRootTranslation (default true)} and any retargeting option of
   *           egomap.defaultOptions() (mode, debug, usePlanes, passes, ...: the core's defaults).
   */
  constructor(egomap, source, target, options = {}) {
    this.egomap = egomap;
    this._ownsSource = !(source instanceof ThreeCharacter);
    this._ownsTarget = !(target instanceof ThreeCharacter);
    this.source = this._ownsSource ? new ThreeCharacter(egomap, source, { name: 'source',
      mapping: options.sourceMapping, measurements: options.sourceMeasurements }) : source;
    try {
      this.target = this._ownsTarget ? new ThreeCharacter(egomap, target, { name: 'target',
        mapping: options.targetMapping, measurements: options.targetMeasurements }) : target;
    } catch (error) {
      if (this._ownsSource) this.source.dispose();
      throw error;
    }
    // Every option the core has, as given (the rest keep the core's defaults).
    const retargetOptions = {};
    for (const { name } of egomap.optionInfos) {
      if (options[name] !== undefined) retargetOptions[name] = options[name];
    }
    try {
      this.retargeter = egomap.createRetargeter(this.source.character, this.target.character,
        retargetOptions);
    } catch (error) {
      this.dispose();
      throw error;
    }
    this.writeRootTranslation = options.writeRootTranslation !== false;
  }

  get mode() { return this.retargeter.mode; }
  set mode(value) { this.retargeter.mode = value; }

  // Copies the source objects' local transforms into the retargeter's input views.
  _readSource() {
    const rotations = this.retargeter.sourceLocalRotations;
    const translations = this.retargeter.sourceLocalTranslations;
    const objects = this.source.objects;
    const scale = this.source.translationScale;
    for (let j = 0; j < objects.length; j++) {
      const o = objects[j];
      if (!o) continue;
      o.quaternion.toArray(rotations, 4 * j);
      translations[3 * j] = o.position.x * scale[j];
      translations[3 * j + 1] = o.position.y * scale[j];
      translations[3 * j + 2] = o.position.z * scale[j];
    }
  }

  // Writes the output views into the target objects.
  _writeTarget() {
    const rotations = this.retargeter.targetLocalRotations;
    const objects = this.target.objects;
    for (const j of this.target.driven) objects[j].quaternion.fromArray(rotations, 4 * j);
    const root = this.target.rootJoint;
    if (this.writeRootTranslation && root >= 0 && objects[root]) {
      objects[root].position.fromArray(this.retargeter.targetLocalTranslations, 3 * root)
        .divideScalar(this.target.translationScale[root]);
    }
  }

  /**
   * Reads the source bones, retargets one frame and writes the target bones. No allocation.
   * frameSeconds: the time since the previous update (the foot planting's source speeds; default
   * 1/30); call reset() after a seek or a jump of the source.
   */
  update(frameSeconds) {
    this._readSource();
    this.retargeter.retarget(undefined, undefined, frameSeconds);
    this._writeTarget();
  }

  /** Forgets the temporal state (the foot planting): after a seek, a loop or a new motion. */
  reset() { this.retargeter.reset(); }

  /**
   * Poses the source from an egomap Clip on the source character (Egomap.remapClip of any loaded
   * motion: glTF, VRMA, BVH) at `time` seconds, retargets and writes the target bones. The
   * source's objects get the sampled pose too, so they show what was retargeted.
   */
  updateFromClip(clip, time) {
    this.retargeter.sampleClip(clip, time);
    this.source.setPose(this.retargeter.sourceLocalRotations,
      this.retargeter.sourceLocalTranslations);
    this.retargeter.retarget();
    this._writeTarget();
  }

  /** Contact metrics of the last update() (see Retargeter.contactMetrics). */
  contactMetrics() { return this.retargeter.contactMetrics(); }

  /**
   * A new THREE.AnimationClip on the target's bone names from a clip on the source's bone names.
   * options: {fps (default 30), name (default `${clip.name}_retargeted`)}. The target's bones
   * are left untouched.
   */
  retargetClip(clip, options = {}) {
    const fps = options.fps || 30;
    if (!(fps > 0) || !(clip.duration >= 0)) throw new Error('retargetClip: bad fps or duration');
    const frameCount = Math.max(1, Math.round(clip.duration * fps) + 1);
    const times = new Float32Array(frameCount);
    for (let f = 0; f < frameCount; f++) times[f] = Math.min(clip.duration, f / fps);
    // Source tracks bound by node name to the source joints.
    const jointOfName = new Map();
    this.source.objects.forEach((o, j) => {
      if (o) {
        jointOfName.set(o.name, j);
        jointOfName.set(this.source.character.jointNames[j], j);
      }
    });
    const bound = [];
    for (const track of clip.tracks) {
      const parsed = PropertyBinding.parseTrackName(track.name);
      const j = jointOfName.get(parsed.nodeName);
      if (j === undefined) continue;
      if (parsed.propertyName === 'quaternion' || parsed.propertyName === 'position') {
        bound.push({ j, rotation: parsed.propertyName === 'quaternion',
          interpolant: track.createInterpolant() });
      }
    }
    if (!bound.length) {
      throw new Error(`retargetClip: no track of '${clip.name}' animates a source bone`);
    }
    const driven = this.target.driven;
    const root = this.target.rootJoint;
    const rotationValues = driven.map(() => new Float32Array(4 * frameCount));
    const rootValues = new Float32Array(3 * frameCount);
    const rotations = this.retargeter.sourceLocalRotations;
    const translations = this.retargeter.sourceLocalTranslations;
    const q = new Quaternion();
    // The clip from its start, at its own frame step: the same temporal state as the native
    // RetargetClip; the live state is forgotten before and after.
    this.retargeter.reset();
    for (let f = 0; f < frameCount; f++) {
      rotations.set(this.source.restRotations);
      translations.set(this.source.restTranslations);
      for (const b of bound) {
        const value = b.interpolant.evaluate(times[f]);
        if (b.rotation) {
          q.fromArray(value).normalize().toArray(rotations, 4 * b.j);
        } else {
          const scale = this.source.translationScale[b.j];
          for (let a = 0; a < 3; a++) translations[3 * b.j + a] = value[a] * scale;
        }
      }
      this.retargeter.retarget(undefined, undefined, 1 / fps);
      const out = this.retargeter.targetLocalRotations;
      driven.forEach((j, k) => rotationValues[k].set(out.subarray(4 * j, 4 * j + 4), 4 * f));
      if (root >= 0) {
        const scale = this.target.translationScale[root];
        for (let a = 0; a < 3; a++) {
          rootValues[3 * f + a] = this.retargeter.targetLocalTranslations[3 * root + a] / scale;
        }
      }
    }
    const tracks = driven.map((j, k) => new QuaternionKeyframeTrack(
      `${this.target.objects[j].name}.quaternion`, times, rotationValues[k]));
    if (root >= 0 && this.writeRootTranslation && this.target.objects[root]) {
      tracks.push(new VectorKeyframeTrack(`${this.target.objects[root].name}.position`, times,
        rootValues));
    }
    this.retargeter.reset();
    return new AnimationClip(options.name || `${clip.name}_retargeted`, clip.duration, tracks);
  }

  /**
   * The download of a retargeted file, with this retargeter's options: `egomap retarget` on the
   * files themselves (Egomap.retargetFiles), so the document is the CLI's (the target's own
   * materials, textures, morph targets and extensions with the new clip), which a three.js
   * exporter of the posed scene cannot give. files: {source, target, motion?} as {name, bytes}.
   * exportOptions: clip, keepAnimations, animationOnly, bufferUri. Returns {bytes, files}.
   */
  exportFiles(files, format = 'glb', exportOptions = {}) {
    const { debug, ...options } = this.retargeter.options;
    return this.egomap.retargetFiles({ ...files, format, options: { ...options, ...exportOptions } });
  }

  /** Frees the C++ memory (and the characters this retargeter built). */
  dispose() {
    this.retargeter?.delete();
    this.retargeter = null;
    if (this._ownsSource) this.source?.dispose();
    if (this._ownsTarget) this.target?.dispose();
  }
}
