// egomap for JavaScript: a small hand-written wrapper over the Embind module (wasm/bindings.cc).
// Works in browsers (ES module build egomap_wasm.mjs) and in Node (CommonJS build
// egomap_wasm_node.cjs). API documented in wasm/README.md, types in wasm/egomap.d.ts.
//
// Every object that holds C++ memory (Asset, Character, Retargeter, Clip) has delete(). Errors are
// JS Errors whose message is the core's Status message (the same text the native CLI prints).
// Per-frame data travels through Float32Array views on the wasm heap that are made once and
// rebuilt only if the heap grows, so retarget() allocates nothing.

import { decodeCompressedGlb, usesCompression } from './gltf_decode.js';

export { decodeCompressedGlb, usesCompression };

const IS_NODE =
  typeof process !== 'undefined' && !!(process.versions && process.versions.node) &&
  typeof window === 'undefined';

// A module whose one function uses a SIMD128 instruction (i32.const 0; i8x16.splat): it
// validates exactly where WebAssembly SIMD is supported.
const SIMD_PROBE = new Uint8Array([0, 97, 115, 109, 1, 0, 0, 0, 1, 5, 1, 96, 0, 1, 123, 3, 2, 1,
  0, 10, 8, 1, 6, 0, 65, 0, 253, 15, 11]);

/** True when this engine runs WebAssembly SIMD128 (the build createEgomap then loads). */
export function wasmSimdSupported() {
  try {
    return typeof WebAssembly === 'object' && WebAssembly.validate(SIMD_PROBE);
  } catch {
    return false;
  }
}

/**
 * Loads the wasm module and returns the API object. options.simd: 'auto' (default: the SIMD128
 * build where the engine supports it, the plain one elsewhere), true or false. A caller's own
 * moduleFactory / wasmBinary / wasmUrl is a plain build unless options.simd is true.
 */
export async function createEgomap(options = {}) {
  let factory = options.moduleFactory;
  const moduleArgs = {};
  if (options.wasmBinary) moduleArgs.wasmBinary = options.wasmBinary;
  const own = !!(factory || options.wasmBinary || options.wasmUrl);
  const wantSimd = options.simd ?? 'auto';
  const simd = wantSimd === 'auto' ? !own && wasmSimdSupported() : !!wantSimd;
  const suffix = simd ? '_simd' : '';
  if (!factory) {
    if (IS_NODE) {
      // Emscripten 3.1.6's loader tries fetch() on a file path under Node 20: hand it the bytes.
      const { createRequire } = await import('node:module');
      const { readFileSync } = await import('node:fs');
      const { fileURLToPath } = await import('node:url');
      const require = createRequire(import.meta.url);
      factory = require(fileURLToPath(new URL(`./egomap_wasm_node${suffix}.cjs`, import.meta.url)));
      if (!moduleArgs.wasmBinary) {
        moduleArgs.wasmBinary = readFileSync(
          fileURLToPath(new URL(`./egomap_wasm_node${suffix}.wasm`, import.meta.url)));
      }
    } else {
      factory = (await (simd ? import('./egomap_wasm_simd.mjs') : import('./egomap_wasm.mjs')))
        .default;
      if (options.wasmUrl) {
        moduleArgs.locateFile = (path) => (path.endsWith('.wasm') ? options.wasmUrl : path);
      }
    }
  }
  const module = await factory(moduleArgs);
  const api = new Egomap(module);
  /** Whether the SIMD128 build was loaded. */
  api.simd = simd;
  return api;
}

const toJson = (v) => (v === undefined || v === null ? '' :
  typeof v === 'string' ? v : JSON.stringify(v));

function checkAlive(object, what) {
  if (!object._native) throw new Error(`${what} was deleted`);
}

/** The API object returned by createEgomap(). */
export class Egomap {
  constructor(module) {
    this.module = module;
    const count = module.humanBoneCount();
    /** VRM 1.0 names of the canonical bones, in the core's HumanBone order. */
    this.humanBoneNames = Array.from({ length: count }, (_, i) => module.humanBoneName(i));
    /** Names of the 8 limb segments (capsules), in LimbSegment order. */
    this.limbSegmentNames = Array.from({ length: module.limbSegmentCount() },
      (_, i) => module.limbSegmentName(i));
    /** The fixed trunk/head mesh topology: 3 vertex ids per triangle. */
    this.trunkTriangles = module.trunkTriangles();
    this.trunkVertexCount = module.trunkVertexCount();
    /** Number of egocentric joints (hands, elbows, feet, knees): 8. */
    this.egocentricJointCount = module.egocentricJointCount();
    /** Canonical bone of each egocentric joint, in the core's order (leftLowerArm, leftHand, ...). */
    this.egocentricJointBones = Array.from({ length: this.egocentricJointCount },
      (_, j) => module.egocentricJointBone(j));
    /**
     * Every retargeting option: {name, type ('bool' | 'int' | 'float' | 'mode'), default, min,
     * max, minExclusive, maxExclusive, range (in words), flag (the CLI's, '' = none), help}.
     */
    this.optionInfos = Object.freeze(Array.from(module.optionInfos(), (o) => Object.freeze(o)));
    this._optionByName = new Map(this.optionInfos.map((o) => [o.name, o]));
  }

  _error() {
    return new Error(this.module.lastError());
  }

  /**
   * Loads a character or motion from the bytes of a .glb / .gltf / .vrm / .vrma / .bvh file.
   * format: '' (detect), 'gltf', 'glb', 'vrm', 'vrma' or 'bvh'; name: for messages only.
   * options.resources: the files a .gltf names ({uri: Uint8Array} or a Map), e.g. from a
   * multi-file drop. options.decoders ({meshopt, draco}, default setDecoders()'s): a .glb with
   * EXT_meshopt_compression or KHR_draco_mesh_compression is decoded here before the core reads it.
   */
  loadAsset(bytes, format = '', name = '', options = {}) {
    if (bytes instanceof ArrayBuffer) bytes = new Uint8Array(bytes);
    if (!(bytes instanceof Uint8Array)) {
      throw new TypeError('loadAsset: bytes must be a Uint8Array or ArrayBuffer (not a string)');
    }
    // Without decoders the core reads the file and names the extension it cannot decode.
    const decoders = options.decoders || this.decoders;
    if (decoders && usesCompression(bytes)) {
      try {
        bytes = decodeCompressedGlb(bytes, decoders || {});
      } catch (e) {
        throw new Error(`${name || 'input'}: ${e.message}`);
      }
    }
    const entries = options.resources instanceof Map ? [...options.resources.entries()] :
      Object.entries(options.resources || {});
    const uris = entries.map(([uri]) => String(uri));
    const datas = entries.map(([, data]) => (data instanceof ArrayBuffer ? new Uint8Array(data) : data));
    const native = this.module.loadAsset(bytes, String(format || ''), String(name || ''), uris, datas);
    if (!native) throw this._error();
    return new Asset(this, native);
  }

  /** The meshopt / Draco decoders loadAsset uses by default: {meshopt, draco} (see gltf_decode.js). */
  setDecoders(decoders) {
    this.decoders = decoders;
  }

  /** Builds a retargetable character. mapping / measurements: objects or JSON strings. */
  buildCharacter(asset, options = {}) {
    checkAlive(asset, 'asset');
    const native = this.module.buildCharacter(asset._native, String(options.name || ''),
      toJson(options.mapping), toJson(options.measurements));
    if (!native) throw this._error();
    return new Character(this, native);
  }

  /**
   * Builds a character from a rig given as arrays, without a file (core rig.h): the same mapping
   * and calibration as a file holding that rig. rig: {names: string[], parents: Int32Array
   * (parent-first, -1 = root), restTranslations (3 per joint), restRotations (x y z w per joint),
   * restScales?, bindTranslations? / bindRotations? / bindScales? (the pose the skin is bound in,
   * default the rest), skinPositions? (3 per vertex, bind pose), skinJoints? (Int32Array, 4 joint
   * indices per vertex, -1 = none), skinWeights? (4 per vertex), skinTriangles? (Uint32Array, 3
   * per triangle), skinBoundJoints? (joints the skin is bound to)}. options: as buildCharacter.
   */
  buildCharacterFromRig(rig, options = {}) {
    if (!rig || !Array.isArray(rig.names)) {
      throw new TypeError('buildCharacterFromRig: rig.names must be an array of joint names');
    }
    const native = this.module.buildCharacterFromRig(rig, String(options.name || ''),
      toJson(options.mapping), toJson(options.measurements));
    if (!native) throw this._error();
    return new Character(this, native);
  }

  /**
   * Clip `clipIndex` of `motion` moved onto the same-named joints of `character` (what the CLI
   * does with --motion): a Clip for Retargeter.sampleClip / retargetClip.
   */
  remapClip(motion, clipIndex, character) {
    checkAlive(motion, 'motion');
    checkAlive(character, 'character');
    const native = this.module.remapClip(motion._native, clipIndex, character._native);
    if (!native) throw this._error();
    return new Clip(native);
  }

  /**
   * The retargeting options with the core's defaults (RetargetOptions, one list in
   * core/include/egomap/retarget_options.h): {mode, debug, usePlanes, epsilon, passes, ...}.
   * A fresh object each call.
   */
  defaultOptions() {
    return this.module.defaultOptions();
  }

  /**
   * options: any of defaultOptions()'s fields (optionInfos has each one's type, range and help);
   * the rest keep the core's defaults. An unknown name or a value of the wrong type throws.
   */
  createRetargeter(source, target, options = {}) {
    checkAlive(source, 'source character');
    checkAlive(target, 'target character');
    const native = this.module.createRetargeter(source._native, target._native,
      this._mergeOptions(options, 'createRetargeter'));
    if (!native) throw this._error();
    return new Retargeter(this, native, source, target);
  }

  // The caller's options over the core's defaults, each checked against its type.
  _mergeOptions(options, where) {
    const merged = this.module.defaultOptions();
    for (const [key, value] of Object.entries(options || {})) {
      if (value === undefined) continue;
      const info = this._optionByName.get(key);
      if (!info) {
        throw new Error(`${where}: unknown option '${key}' (options: ` +
          `${this.optionInfos.map((o) => o.name).join(', ')})`);
      }
      const ok = info.type === 'bool' ? typeof value === 'boolean' :
        info.type === 'mode' ? typeof value === 'string' :
          info.type === 'int' ? Number.isInteger(value) : typeof value === 'number';
      if (!ok) throw new TypeError(`${where}: ${key} must be ${info.range}, not ${JSON.stringify(value)}`);
      merged[key] = value;
    }
    return merged;
  }

  /**
   * The .glb (Uint8Array) egomap retarget writes: the asset's own document (materials, images,
   * morph targets, extensions...) with the given clips. options.keepAnimations keeps the file's
   * clips; options.includeMeshes false writes only the nodes and the clips.
   */
  writeGlb(asset, clips = [], options = {}) {
    checkAlive(asset, 'asset');
    const list = new this.module.ClipList();
    try {
      for (const clip of clips) {
        checkAlive(clip, 'clip');
        list.push(clip._native);
      }
      const bytes = this.module.writeGlb(asset._native, list, options.includeMeshes !== false,
        options.keepAnimations === true);
      if (!bytes) throw this._error();
      return bytes;
    } finally {
      list.delete();
    }
  }

  /**
   * A retargeted clip on the target in any output format, as `egomap retarget --out x.<format>`
   * writes it: format 'glb' | 'gltf' | 'vrm' (VRM targets) | 'vrma' | 'bvh'. Returns
   * {bytes, files}; files are the {uri, bytes} a .gltf names beside it.
   * options: keepAnimations, animationOnly, bufferUri (.gltf, default 'scene.bin').
   */
  exportClip(asset, character, clip, format, options = {}) {
    checkAlive(asset, 'asset');
    checkAlive(character, 'character');
    checkAlive(clip, 'clip');
    const out = this.module.exportClip(asset._native, character._native, clip._native,
      String(format), options.keepAnimations === true, options.animationOnly === true,
      String(options.bufferUri || ''));
    if (!out) throw this._error();
    return out;
  }

  /**
   * `egomap retarget` in one call, on files given as {name, bytes[, resources]} (the bytes a
   * Uint8Array; resources as loadAsset's): retargets `motion`'s clip (options.clip: its name or
   * index, else the first; without a motion the source file's own first clip) from `source` onto
   * `target` and writes it in `format` ('glb' default, 'gltf', 'vrm', 'vrma', 'bvh') as the CLI
   * writes `--out x.<format>`. options: every RetargetOptions field, keepAnimations,
   * animationOnly, bufferUri. Returns {bytes, files} (exportClip). Frees everything it made.
   */
  retargetFiles({ source, target, motion = null, format = 'glb', options = {} }) {
    const owned = [];
    const keep = (x) => { owned.push(x); return x; };
    const load = (file, what) => {
      if (!file || !file.bytes) throw new Error(`retargetFiles: ${what} needs {name, bytes}`);
      return keep(this.loadAsset(file.bytes, '', file.name || what, { resources: file.resources }));
    };
    const { clip: clipChoice, keepAnimations, animationOnly, bufferUri, ...retargetOptions } = options;
    try {
      const sourceAsset = load(source, 'source');
      const targetAsset = load(target, 'target');
      const sourceCharacter = keep(this.buildCharacter(sourceAsset, { name: source.name }));
      const targetCharacter = keep(this.buildCharacter(targetAsset, { name: target.name }));
      const motionAsset = motion ? load(motion, 'motion') : sourceAsset;
      let index = 0;
      if (typeof clipChoice === 'string') {
        index = motionAsset.clips.findIndex((c) => c.name === clipChoice);
        if (index < 0) {
          throw new Error(`retargetFiles: '${motion ? motion.name : source.name}' has no clip ` +
            `'${clipChoice}' (clips: ${motionAsset.clips.map((c) => c.name).join(', ') || 'none'})`);
        }
      } else if (clipChoice !== undefined) {
        index = clipChoice | 0;
      }
      const clip = keep(this.remapClip(motionAsset, index, sourceCharacter));
      const retargeter = keep(this.createRetargeter(sourceCharacter, targetCharacter,
        { ...retargetOptions, debug: false }));
      const result = keep(retargeter.retargetClip(clip));
      return this.exportClip(targetAsset, targetCharacter, result, format,
        { keepAnimations, animationOnly, bufferUri });
    } finally {
      for (const x of owned.reverse()) x.delete();
    }
  }
}

/** A loaded file: skeleton, meshes, clips. */
export class Asset {
  constructor(api, native) {
    this._api = api;
    this._native = native;
    this.format = native.format();
    this.jointCount = native.jointCount();
    this.jointNames = Array.from({ length: this.jointCount }, (_, i) => native.jointName(i));
    this.parents = Int32Array.from({ length: this.jointCount }, (_, i) => native.parent(i));
    this.sourceIndices = Int32Array.from({ length: this.jointCount },
      (_, i) => native.sourceIndex(i));
    this.meshCount = native.meshCount();
    this.skinCount = native.skinCount();
    this.units = native.units();
    this.unitScale = native.unitScale();
    this.hasHumanoidHint = native.hasHumanoidHint();
    this.warnings = Array.from({ length: native.warningCount() }, (_, i) => native.warning(i));
    this.clips = [];
    for (let i = 0; i < native.clipCount(); i++) {
      const clip = native.clip(i);
      this.clips.push({ name: clip.name(), duration: clip.duration(), frameRate: clip.frameRate(),
        frameCount: clip.frameCount() });
      clip.delete();
    }
    this._buffer = null;
  }

  _views() {
    checkAlive(this, 'asset');
    const heap = this._api.module.HEAPF32;
    if (this._buffer !== heap.buffer) {
      const n = this.jointCount;
      this._buffer = heap.buffer;
      this._rotations = new Float32Array(heap.buffer, this._native.rotationsPtr(), 4 * n);
      this._translations = new Float32Array(heap.buffer, this._native.translationsPtr(), 3 * n);
      this._scales = new Float32Array(heap.buffer, this._native.scalesPtr(), 3 * n);
    }
  }

  /** Local rotations (x, y, z, w per joint) of the last sampleClip() (rest pose at first). */
  get localRotations() { this._views(); return this._rotations; }
  get localTranslations() { this._views(); return this._translations; }
  get localScales() { this._views(); return this._scales; }

  /** Samples clip `index` at `time` seconds into localRotations / localTranslations / localScales. */
  sampleClip(index, time) {
    checkAlive(this, 'asset');
    if (!this._native.sampleClip(index, time)) throw this._api._error();
  }

  /** A clip of this asset as an object holding C++ memory (for retargetClip / writeGlb). */
  clip(index) {
    checkAlive(this, 'asset');
    const native = this._native.clip(index);
    if (!native) throw this._api._error();
    return new Clip(native);
  }

  delete() {
    if (this._native) this._native.delete();
    this._native = null;
  }
}

/** An animation clip held in C++ memory. */
export class Clip {
  constructor(native) {
    this._native = native;
    this.name = native.name();
    this.duration = native.duration();
    this.frameRate = native.frameRate();
    this.frameCount = native.frameCount();
  }

  delete() {
    if (this._native) this._native.delete();
    this._native = null;
  }
}

/** A character ready for retargeting. */
export class Character {
  constructor(api, native) {
    this._api = api;
    this._native = native;
    this.name = native.name();
    this.jointCount = native.jointCount();
    this.jointNames = Array.from({ length: this.jointCount }, (_, i) => native.jointName(i));
    this.parents = Int32Array.from({ length: this.jointCount }, (_, i) => native.parent(i));
    this.height = native.height();
    this.hipsHeight = native.hipsHeight();
    /** The body's facing at rest, a horizontal unit vector in the rig's space. */
    this.forward = Float32Array.from({ length: 3 }, (_, a) => native.forward(a));
    this.surfaceSource = native.surfaceSource();
    /** Canonical bone name -> joint index (bones not present are left out). */
    this.humanoid = {};
    /** Canonical bone name -> joint index, optional bones resolved to a present joint. */
    this.resolvedJoints = {};
    api.humanBoneNames.forEach((bone, i) => {
      const joint = native.humanoidJoint(i);
      if (joint >= 0) this.humanoid[bone] = joint;
      const resolved = native.resolvedJoint(i);
      if (resolved >= 0) this.resolvedJoints[bone] = resolved;
    });
    this.capsuleRadii = Float32Array.from({ length: api.limbSegmentNames.length },
      (_, i) => native.capsuleRadius(i));
  }

  delete() {
    if (this._native) this._native.delete();
    this._native = null;
  }
}

/** A source -> target retargeter with preallocated per-frame input and output views. */
export class Retargeter {
  constructor(api, native, source, target) {
    this._api = api;
    this._native = native;
    this.source = { name: source.name, jointCount: native.sourceJointCount() };
    this.target = { name: target.name, jointCount: native.targetJointCount() };
    this.sourceRootJoint = native.sourceRootJoint();
    this.targetRootJoint = native.targetRootJoint();
    this.debugEnabled = native.debugEnabled();
    this._buffer = null;
    this._debugKey = '';
    this._debug = null;
    this._sampledTime = NaN;  // of the last sampleClip()/sampleSource(), for retarget()'s time step
    this._retargetedTime = NaN;
  }

  _views() {
    checkAlive(this, 'retargeter');
    const module = this._api.module;
    const buffer = module.HEAPF32.buffer;
    if (this._buffer === buffer) return;
    const f32 = (ptr, n) => new Float32Array(buffer, ptr, n);
    const ns = this.source.jointCount;
    const nt = this.target.jointCount;
    const n = this._native;
    this._buffer = buffer;
    this._sourceRotations = f32(n.sourceRotationsPtr(), 4 * ns);
    this._sourceTranslations = f32(n.sourceTranslationsPtr(), 3 * ns);
    this._sourceScales = f32(n.sourceScalesPtr(), 3 * ns);
    this._targetRotations = f32(n.targetRotationsPtr(), 4 * nt);
    this._targetTranslations = f32(n.targetTranslationsPtr(), 3 * nt);
    this._targetScales = f32(n.targetScalesPtr(), 3 * nt);
    this._sourceRoot = this._sourceTranslations.subarray(3 * this.sourceRootJoint,
      3 * this.sourceRootJoint + 3);
    this._targetRoot = this._targetTranslations.subarray(3 * this.targetRootJoint,
      3 * this.targetRootJoint + 3);
  }

  /** Input: local rotations of every source joint, x y z w per joint. Write into it directly. */
  get sourceLocalRotations() { this._views(); return this._sourceRotations; }
  /** Input: local translations of every source joint (rest values unless written). */
  get sourceLocalTranslations() { this._views(); return this._sourceTranslations; }
  get sourceLocalScales() { this._views(); return this._sourceScales; }
  /** Input: the local translation of the source hips (a view into sourceLocalTranslations). */
  get sourceRootTranslation() { this._views(); return this._sourceRoot; }
  /** Output: local rotations of every target joint, x y z w per joint. */
  get targetLocalRotations() { this._views(); return this._targetRotations; }
  get targetLocalTranslations() { this._views(); return this._targetTranslations; }
  get targetLocalScales() { this._views(); return this._targetScales; }
  /** Output: the local translation of the target hips (a view into targetLocalTranslations). */
  get targetRootTranslation() { this._views(); return this._targetRoot; }

  /** The options it was made with (every field), as defaultOptions() gives them. */
  get options() { checkAlive(this, 'retargeter'); return this._native.options(); }

  get mode() { checkAlive(this, 'retargeter'); return this._native.mode(); }
  set mode(value) {
    checkAlive(this, 'retargeter');
    if (!this._native.setMode(String(value))) throw this._api._error();
  }

  /**
   * Retargets one frame. Arguments are optional: when given they are copied into the input views
   * (sourceLocalRotations: 4 floats per source joint; sourceRootTranslation: 3 floats); when not,
   * whatever is in the input views is used. Results are in the target* views. frameSeconds: the
   * time since the previous frame, for the foot planting's source speeds; by default the step
   * between the times of the last two sampleClip()/sampleSource() calls before a retarget() (the
   * native RetargetClip's 1 / rate when frames are sampled in order), else 1/30. Call reset() on a
   * seek or a loop.
   */
  retarget(sourceLocalRotations, sourceRootTranslation, frameSeconds) {
    if (frameSeconds === undefined) {
      const step = this._sampledTime - this._retargetedTime;
      frameSeconds = step > 0 && step < 0.25 ? Math.fround(step) : 1 / 30;
    }
    this._retargetedTime = this._sampledTime;
    this._views();
    if (sourceLocalRotations && sourceLocalRotations !== this._sourceRotations) {
      if (sourceLocalRotations.length !== this._sourceRotations.length) {
        throw new Error(`retarget: sourceLocalRotations has ${sourceLocalRotations.length} ` +
          `values, expected ${this._sourceRotations.length} (4 per source joint)`);
      }
      this._sourceRotations.set(sourceLocalRotations);
    }
    if (sourceRootTranslation && sourceRootTranslation !== this._sourceRoot) {
      if (sourceRootTranslation.length !== 3) {
        throw new Error('retarget: sourceRootTranslation must have 3 values');
      }
      this._sourceRoot.set(sourceRootTranslation);
    }
    if (!this._native.retarget(Number(frameSeconds))) throw this._api._error();
  }

  /** Forgets the foot planting's past frames (the retargeter's only temporal state): on a seek. */
  reset() {
    checkAlive(this, 'retargeter');
    this._native.reset();
    this._retargetedTime = NaN;
  }

  /** Whether the heel or toe of foot `side` (0 left, 1 right) is planted on the last frame. */
  footPlanted(side) { checkAlive(this, 'retargeter'); return this._native.footPlanted(side | 0); }

  /** Fills the input views from clip `clipIndex` of `asset` (source skeleton) at `time` s. */
  sampleSource(asset, clipIndex, time) {
    checkAlive(this, 'retargeter');
    checkAlive(asset, 'asset');
    if (!this._native.sampleSource(asset._native, clipIndex, time)) throw this._api._error();
    this._sampledTime = Number(time);
  }

  /** Fills the input views from a Clip on the source skeleton (see Egomap.remapClip) at `time`. */
  sampleClip(clip, time) {
    checkAlive(this, 'retargeter');
    checkAlive(clip, 'clip');
    if (!this._native.sampleClip(clip._native, time)) throw this._api._error();
    this._sampledTime = Number(time);
  }

  /** sampleSource() then retarget(). */
  retargetAt(asset, clipIndex, time, frameSeconds) {
    this.sampleSource(asset, clipIndex, time);
    this.retarget(undefined, undefined, frameSeconds);
  }

  /** Retargets a whole source clip (from asset.clip(i)) into a new target Clip. */
  retargetClip(clip) {
    checkAlive(this, 'retargeter');
    checkAlive(clip, 'clip');
    const native = this._native.retargetClip(clip._native);
    if (!native) throw this._api._error();
    return new Clip(native);
  }

  /**
   * Contact metrics of the last frame (METHOD.md section 8, core metrics.h): where a source limb
   * joint touches a surface element, |target gap / target height - source gap / source height|.
   * Returns a reused object {contactCount, meanContactError, maxContactError, trunkPenetration,
   * capsulePenetration, orderViolations} and per egocentric joint (egomap.egocentricJointCount,
   * core order: hands, elbows, feet, knees): inContact, element, sourceGap and targetGap (metres,
   * the limb surface's gap to the element, negative inside) and gapChange (targetGap / target
   * height - sourceGap / source height: > 0 the contact floats off, < 0 it sinks in).
   * skin holds the same frame measured on the skins (part pairs within 1 cm on the source, kept
   * when the target gap is <= 1.5 % of its height and the depth <= 1 cm beyond the source's);
   * options.skin false leaves it out (it skins both meshes: about 1.6 ms natively for a frame
   * with contacts, where the rest costs microseconds), and skin keeps its last values.
   */
  contactMetrics(options = {}) {
    checkAlive(this, 'retargeter');
    const n = this._native;
    if (!n.measureContacts()) throw this._api._error();
    const joints = this._api.egocentricJointCount;
    const m = this._metrics || (this._metrics = {
      inContact: new Uint8Array(joints),
      element: new Int32Array(joints),
      sourceGap: new Float32Array(joints),
      targetGap: new Float32Array(joints),
      gapChange: new Float32Array(joints),
    });
    m.contactCount = n.contactCount();
    m.meanContactError = m.contactCount > 0 ? n.meanContactError() : null;
    m.maxContactError = n.maxContactError();
    m.trunkPenetration = n.trunkPenetration();
    m.capsulePenetration = n.capsulePenetration();
    m.orderViolations = n.orderViolations();
    const hs = n.sourceHeight();
    const ht = n.targetHeight();
    for (let j = 0; j < joints; j++) {
      m.inContact[j] = n.jointInContact(j) ? 1 : 0;
      m.element[j] = n.jointElement(j);
      m.sourceGap[j] = n.jointSourceGap(j);
      m.targetGap[j] = n.jointTargetGap(j);
      m.gapChange[j] = m.inContact[j] ? m.targetGap[j] / ht - m.sourceGap[j] / hs : 0;
    }
    const s = m.skin || (m.skin = { contacts: 0, measured: 0, kept: 0, maxGap: 0,
      maxExtraDepth: 0, sourceIsSkin: false, targetIsSkin: false });
    if (options.skin === false) return m;
    // On the skin (core skin_contacts.h): the crude surface stands in on a side without skin.
    if (!n.measureSkinContacts()) throw this._api._error();
    s.contacts = n.skinContactCount();
    s.measured = n.skinMeasuredCount();
    s.kept = n.skinKeptCount();
    s.maxGap = n.skinMaxGap();
    s.maxExtraDepth = n.skinMaxExtraDepth();
    s.sourceIsSkin = n.sourceIsSkin();
    s.targetIsSkin = n.targetIsSkin();
    return m;
  }

  /** Mean contact error of the last frame, null when no source joint touches the body. */
  contactError() {
    checkAlive(this, 'retargeter');
    const n = this._native;
    if (!n.measureContacts()) throw this._api._error();
    return n.contactCount() > 0 ? n.meanContactError() : null;
  }

  /** Debug data of the last frame as typed-array views (valid until the next retarget()). */
  debug() {
    this._views();
    const n = this._native;
    const points = n.referencePointCount();
    const planes = n.planeCount();
    const key = `${n.debugGeneration()}:${points}:${planes}`;
    if (this._debug && this._debugKey === key && this._debugBuffer === this._buffer) {
      return this._debug;
    }
    const buffer = this._buffer;
    const layout = n.debugLayout();
    const f32 = (name, count) => new Float32Array(buffer, layout[name], count);
    const i32 = (name, count) => new Int32Array(buffer, layout[name], count);
    const capsules = this._api.limbSegmentNames.length;
    const joints = this._api.egocentricJointCount;
    const surface = (prefix) => ({
      trunkVerticesWorld: f32(`${prefix}TrunkVerticesWorld`, 3 * this._api.trunkVertexCount),
      trunkTriangles: this._api.trunkTriangles,
      capsuleStartWorld: f32(`${prefix}CapsuleStartWorld`, 3 * capsules),
      capsuleEndWorld: f32(`${prefix}CapsuleEndWorld`, 3 * capsules),
      capsuleRadius: f32(`${prefix}CapsuleRadius`, capsules),
    });
    this._debug = {
      referencePointCount: points,
      referencePoints: {
        sourceWorld: f32('referenceSourceWorld', 3 * points),
        targetWorld: f32('referenceTargetWorld', 3 * points),
        candidateWorld: f32('referenceCandidateWorld', 3 * points),
        importance: f32('referenceImportance', points),
        joint: i32('referenceJoint', points),
        element: i32('referenceElement', points),
      },
      targetPositionWorld: f32('targetPositionWorld', 3 * joints),
      solvedPositionWorld: f32('solvedPositionWorld', 3 * joints),
      planeCount: planes,
      planes: {
        pointWorld: f32('planePointWorld', 3 * planes),
        normalWorld: f32('planeNormalWorld', 3 * planes),
        sigma: f32('planeSigma', planes),
        constrainedSegment: i32('planeConstrainedSegment', planes),
        referenceSegment: i32('planeReferenceSegment', planes),
      },
      sourceSurface: surface('source'),
      targetSurface: surface('target'),
    };
    this._debugKey = key;
    this._debugBuffer = buffer;
    return this._debug;
  }

  delete() {
    if (this._native) this._native.delete();
    this._native = null;
    this._buffer = null;
    this._debug = null;
  }
}
