// egomap for JavaScript: a small hand-written wrapper over the Embind module (wasm/bindings.cc).
// Works in browsers (ES module build egomap_wasm.mjs) and in Node (CommonJS build
// egomap_wasm_node.cjs). API documented in wasm/README.md, types in wasm/egomap.d.ts.
//
// Every object that holds C++ memory (Asset, Character, Retargeter, Clip) has delete(). Errors are
// JS Errors whose message is the core's Status message (the same text the native CLI prints).
// Per-frame data travels through Float32Array views on the wasm heap that are made once and
// rebuilt only if the heap grows, so retarget() allocates nothing.

const IS_NODE =
  typeof process !== 'undefined' && !!(process.versions && process.versions.node) &&
  typeof window === 'undefined';

/** Loads the wasm module and returns the API object. */
export async function createEgomap(options = {}) {
  let factory = options.moduleFactory;
  const moduleArgs = {};
  if (options.wasmBinary) moduleArgs.wasmBinary = options.wasmBinary;
  if (!factory) {
    if (IS_NODE) {
      // Emscripten 3.1.6's loader tries fetch() on a file path under Node 20: hand it the bytes.
      const { createRequire } = await import('node:module');
      const { readFileSync } = await import('node:fs');
      const { fileURLToPath } = await import('node:url');
      const require = createRequire(import.meta.url);
      factory = require(fileURLToPath(new URL('./egomap_wasm_node.cjs', import.meta.url)));
      if (!moduleArgs.wasmBinary) {
        moduleArgs.wasmBinary = readFileSync(
          fileURLToPath(new URL('./egomap_wasm_node.wasm', import.meta.url)));
      }
    } else {
      factory = (await import('./egomap_wasm.mjs')).default;
      if (options.wasmUrl) {
        moduleArgs.locateFile = (path) => (path.endsWith('.wasm') ? options.wasmUrl : path);
      }
    }
  }
  const module = await factory(moduleArgs);
  return new Egomap(module);
}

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
  }

  _error() {
    return new Error(this.module.lastError());
  }

  /**
   * Loads a character or motion from the bytes of a .glb / .gltf / .vrm / .vrma / .bvh file.
   * format: '' (detect), 'gltf', 'glb', 'vrm', 'vrma' or 'bvh'; name: for messages only.
   */
  loadAsset(bytes, format = '', name = '') {
    if (bytes instanceof ArrayBuffer) bytes = new Uint8Array(bytes);
    if (!(bytes instanceof Uint8Array)) {
      throw new TypeError('loadAsset: bytes must be a Uint8Array or ArrayBuffer (not a string)');
    }
    const native = this.module.loadAsset(bytes, String(format || ''), String(name || ''));
    if (!native) throw this._error();
    return new Asset(this, native);
  }

  /** Builds a retargetable character. mapping / measurements: objects or JSON strings. */
  buildCharacter(asset, options = {}) {
    checkAlive(asset, 'asset');
    const toJson = (v) => (v === undefined || v === null ? '' :
      typeof v === 'string' ? v : JSON.stringify(v));
    const native = this.module.buildCharacter(asset._native, String(options.name || ''),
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
   * mode: 'egocentric' (default) or 'baseline'; debug (default true): fill debug() each frame;
   * surfaceGap, trunkClearance, contactAnchor and armPair (default true), passStep (default 0.5),
   * importanceCutoff (default 1e-4; 0 blends every entry, as the paper), footPlanting and
   * legsFollowSource (default true): RetargetOptions of the core (docs/choices.md "Surface gap",
   * "Trunk clearance", "Contact anchoring", "Arm pair refinement", "Passes", "Importance cutoff",
   * "Floor and foot planting", "Legs away from contact").
   */
  createRetargeter(source, target, options = {}) {
    checkAlive(source, 'source character');
    checkAlive(target, 'target character');
    const native = this.module.createRetargeter(source._native, target._native,
      String(options.mode || 'egocentric'), options.debug !== false, options.surfaceGap !== false,
      options.trunkClearance !== false, options.contactAnchor !== false,
      options.passStep === undefined ? 0.5 : Number(options.passStep),
      options.importanceCutoff === undefined ? 1e-4 : Number(options.importanceCutoff),
      options.armPair !== false, options.footPlanting !== false,
      options.legsFollowSource !== false);
    if (!native) throw this._error();
    return new Retargeter(this, native, source, target);
  }

  /** A .glb (Uint8Array) of the asset's nodes, skins and meshes with the given clips. */
  writeGlb(asset, clips = [], options = {}) {
    checkAlive(asset, 'asset');
    const list = new this.module.ClipList();
    try {
      for (const clip of clips) {
        checkAlive(clip, 'clip');
        list.push(clip._native);
      }
      const bytes = this.module.writeGlb(asset._native, list, options.includeMeshes !== false);
      if (!bytes) throw this._error();
      return bytes;
    } finally {
      list.delete();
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
   * joint touches a surface element, |target distance / target height - source distance / source
   * height|. Returns a reused object {contactCount, meanContactError, maxContactError,
   * trunkPenetration, capsulePenetration, orderViolations}.
   */
  contactMetrics() {
    checkAlive(this, 'retargeter');
    const n = this._native;
    if (!n.measureContacts()) throw this._api._error();
    const m = this._metrics || (this._metrics = {});
    m.contactCount = n.contactCount();
    m.meanContactError = m.contactCount > 0 ? n.meanContactError() : null;
    m.maxContactError = n.maxContactError();
    m.trunkPenetration = n.trunkPenetration();
    m.capsulePenetration = n.capsulePenetration();
    m.orderViolations = n.orderViolations();
    return m;
  }

  /** Mean contact error of the last frame, null when no source joint touches the body. */
  contactError() {
    return this.contactMetrics().meanContactError;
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
    const surface = (prefix) => ({
      trunkVerticesWorld: f32(`${prefix}TrunkVerticesWorld`, 3 * this._api.trunkVertexCount),
      trunkTriangles: this._api.trunkTriangles,
      capsuleStartWorld: f32(`${prefix}CapsuleStartWorld`, 24),
      capsuleEndWorld: f32(`${prefix}CapsuleEndWorld`, 24),
      capsuleRadius: f32(`${prefix}CapsuleRadius`, 8),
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
      targetPositionWorld: f32('targetPositionWorld', 24),
      solvedPositionWorld: f32('solvedPositionWorld', 24),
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
