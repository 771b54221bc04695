// Types of wasm/egomap.js (the egomap WebAssembly API). See wasm/README.md.

export interface CreateEgomapOptions {
  /** An Emscripten module factory to use instead of the bundled build. */
  moduleFactory?: (args: object) => Promise<unknown>;
  /** The .wasm bytes (Node reads them itself when omitted). */
  wasmBinary?: Uint8Array | ArrayBuffer;
  /** Browser: URL of egomap_wasm.wasm when it is not next to egomap_wasm.mjs. */
  wasmUrl?: string;
  /**
   * 'auto' (default): the SIMD128 build where the engine supports WebAssembly SIMD, the plain
   * build elsewhere (or when moduleFactory / wasmBinary / wasmUrl is given); true / false force it.
   */
  simd?: boolean | 'auto';
}

/** Loads the module. Rejects if the wasm cannot be instantiated. */
export function createEgomap(options?: CreateEgomapOptions): Promise<Egomap>;
/** True when this engine runs WebAssembly SIMD128 (feature detection by WebAssembly.validate). */
export function wasmSimdSupported(): boolean;

export type RetargetMode = 'egocentric' | 'baseline';

export interface ClipInfo {
  name: string;
  duration: number;
  frameRate: number;
  frameCount: number;
}

export interface BuildCharacterOptions {
  name?: string;
  /** Canonical bone name -> file joint name, e.g. {leftUpperArm: 'Bip01 L UpperArm'}. */
  mapping?: Record<string, string> | string;
  /** Appendix Table 1 measurements in metres (height, armLength, ...) for skeleton-only files. */
  measurements?: Record<string, number> | string;
}

/**
 * The retargeting options, field for field the core's RetargetOptions (one list in
 * core/include/egomap/retarget_options.h; tests/node/options.test.mjs fails when this interface
 * and the core differ). Egomap.defaultOptions() has the defaults, Egomap.optionInfos the ranges.
 */
export interface RetargetOptions {
  /** 'egocentric' (the paper's method, default) or 'baseline' (rotation copy). */
  mode: RetargetMode;
  /** Fill debug() every frame (default false). */
  debug: boolean;
  /** Spatial-order half-space constraints between limbs (default true; METHOD.md section 5). */
  usePlanes: boolean;
  /** The Appendix A epsilon of the importance weights, metres, > 0 (default 1e-3). */
  epsilon: number;
  /** Denormalise-and-solve passes, 1 to 4 (default 2; docs/choices.md "Passes"). */
  passes: number;
  /** Scale the gap between the limb's surface and the body, not the joint centre (default true;
   * docs/choices.md "Surface gap"). */
  surfaceGap: boolean;
  /** Keep the upper arms' outer half out of the trunk (default true; docs/choices.md
   * "Trunk clearance"). */
  trunkClearance: boolean;
  /** Take a touching hand's or foot's distance to the element it touches from that element's own
   * candidate (default true; docs/choices.md "Contact anchoring"). */
  contactAnchor: boolean;
  /** Fraction of the way the capsules move between passes, in (0, 1] (default 0.5;
   * docs/choices.md "Passes"). */
  passStep: number;
  /** Entries below this share of a joint's importance sum are left out of the blend, in [0, 0.5)
   * (default 1e-4; 0 blends every entry, as the paper; docs/choices.md "Importance cutoff"). */
  importanceCutoff: number;
  /** Refine the two arms together after the limb IK (default true; docs/choices.md "Arm pair
   * refinement"). */
  armPair: boolean;
  /** Hands and feet as elements of their own: the surface gap takes each effector's skin extent
   * toward the element (palm, back of the hand, fingertips, heel, sole, toes), so the touching
   * point lands where the coordinates say (default false: measured worse on the skin so far;
   * docs/choices.md "Effector extent"). */
  effectorExtent: boolean;
  /** The floor as an element for the feet, online foot planting and stride-scaled root motion
   * (default true; docs/choices.md "Floor and foot planting"). The retargeter's only temporal
   * state: Retargeter.reset() forgets it. */
  footPlanting: boolean;
  /** Legs far from every element follow the base retarget (default true; docs/choices.md "Legs
   * away from contact"). */
  legsFollowSource: boolean;
  /** The paper's plain method for comparison: every extension off, one pass on the base pose
   * (default false). */
  paper: boolean;
}

/** Any of the options; the others keep the core's defaults. */
export type CreateRetargeterOptions = Partial<RetargetOptions>;

/** One entry of the core's option list. */
export interface RetargetOptionInfo {
  name: keyof RetargetOptions;
  type: 'bool' | 'int' | 'float' | 'mode';
  default: boolean | number | string;
  min: number;
  max: number;
  minExclusive: boolean;
  maxExclusive: boolean;
  /** The valid values in words, e.g. "in (0, 1]". */
  range: string;
  /** The CLI flag without "--" ('' = none), e.g. "no-arm-pair". */
  flag: string;
  /** One line of help. */
  help: string;
}

/** A rig as arrays (Egomap.buildCharacterFromRig; core rig.h). */
export interface RigArrays {
  names: string[];
  /** Parent-first: parents[i] < i, -1 for a root. */
  parents: Int32Array | number[];
  restTranslations: Float32Array | number[];
  /** x y z w per joint. */
  restRotations: Float32Array | number[];
  restScales?: Float32Array | number[];
  /** The pose the skin is bound in (default: the rest). */
  bindTranslations?: Float32Array | number[];
  bindRotations?: Float32Array | number[];
  bindScales?: Float32Array | number[];
  /** Bind-pose skin: 3 per vertex. */
  skinPositions?: Float32Array | number[];
  /** 4 joint indices per vertex, -1 = none. */
  skinJoints?: Int32Array | number[];
  /** 4 weights per vertex. */
  skinWeights?: Float32Array | number[];
  /** 3 vertex ids per triangle. */
  skinTriangles?: Uint32Array | number[];
  /** The joints the skin is bound to (allowed for name matching); default every joint. */
  skinBoundJoints?: Int32Array | number[];
}

export interface WriteGlbOptions {
  /** false: only the nodes and the clips (--animation-only). Default true. */
  includeMeshes?: boolean;
  /** Keep the file's own animations beside the new clips. Default false. */
  keepAnimations?: boolean;
}

/** Decoders for compressed glTF (npm meshoptimizer's MeshoptDecoder, draco3d's decoder module). */
export interface GltfDecoders {
  meshopt?: unknown;
  draco?: unknown;
}

export interface LoadAssetOptions {
  /** The files a .gltf names by relative URI: its .bin buffers and images. */
  resources?: Record<string, Uint8Array | ArrayBuffer> | Map<string, Uint8Array | ArrayBuffer>;
  decoders?: GltfDecoders;
}

export type OutputFormat = 'glb' | 'gltf' | 'vrm' | 'vrma' | 'bvh';

export interface ExportOptions {
  keepAnimations?: boolean;
  animationOnly?: boolean;
  /** .gltf: the name of the buffer file written beside it. Default 'scene.bin'. */
  bufferUri?: string;
}

export interface ExportedFiles {
  bytes: Uint8Array;
  /** What a .gltf names beside it. */
  files: { uri: string; bytes: Uint8Array }[];
}

/** A .glb with EXT_meshopt_compression / KHR_draco_mesh_compression decoded (else the input). */
export function decodeCompressedGlb(bytes: Uint8Array, decoders?: GltfDecoders): Uint8Array;
export function usesCompression(bytes: Uint8Array): boolean;

export class Egomap {
  /** The raw Embind module. */
  readonly module: unknown;
  /** Whether createEgomap loaded the SIMD128 build. */
  simd: boolean;
  /** VRM 1.0 canonical bone names in the core's HumanBone order. */
  readonly humanBoneNames: string[];
  /** The 8 limb segments (capsules) in LimbSegment order. */
  readonly limbSegmentNames: string[];
  /** Fixed trunk/head mesh: 3 vertex ids per triangle. */
  readonly trunkTriangles: Uint32Array;
  readonly trunkVertexCount: number;
  /** The egocentric joints (hands, elbows, feet, knees): 8. */
  readonly egocentricJointCount: number;
  /** Canonical bone of each egocentric joint, in the core's order (leftLowerArm, leftHand, ...). */
  readonly egocentricJointBones: readonly string[];
  /** The core's option list, in RetargetOptions order. */
  readonly optionInfos: readonly RetargetOptionInfo[];
  /** The core's default options (a fresh object). */
  defaultOptions(): RetargetOptions;
  /** Throws Error (the core's message, e.g. "not a humanoid: missing leftLowerArm") on bad input. */
  loadAsset(bytes: Uint8Array | ArrayBuffer, format?: string, name?: string,
            options?: LoadAssetOptions): Asset;
  setDecoders(decoders: GltfDecoders): void;
  exportClip(asset: Asset, character: Character, clip: Clip, format: OutputFormat,
             options?: ExportOptions): ExportedFiles;
  /** `egomap retarget` in one call on files: the CLI's document in `format` (default 'glb').
   * options: RetargetOptions fields, clip (name or index of the motion's clip), keepAnimations,
   * animationOnly, bufferUri. */
  retargetFiles(files: {
    source: RetargetFile; target: RetargetFile; motion?: RetargetFile | null;
    format?: OutputFormat;
    options?: Partial<RetargetOptions> & ExportOptions & { clip?: string | number };
  }): ExportedFiles;
  buildCharacter(asset: Asset, options?: BuildCharacterOptions): Character;
  /** A character from arrays, without a file: the same as a file holding that rig. */
  buildCharacterFromRig(rig: RigArrays, options?: BuildCharacterOptions): Character;
  createRetargeter(source: Character, target: Character,
                   options?: CreateRetargeterOptions): Retargeter;
  /** Clip `clipIndex` of `motion` on the same-named joints of `character` (CLI --motion). */
  remapClip(motion: Asset, clipIndex: number, character: Character): Clip;
  /** A .glb of the asset (nodes, skins, meshes) with the given clips. */
  writeGlb(asset: Asset, clips?: Clip[], options?: WriteGlbOptions): Uint8Array;
}

/** A file for retargetFiles: its name (for messages), bytes and a .gltf's resources. */
export interface RetargetFile {
  name: string;
  bytes: Uint8Array;
  resources?: LoadAssetOptions['resources'];
}

/** A loaded file. Holds C++ memory: call delete() when done. */
export class Asset {
  readonly format: string;
  readonly jointCount: number;
  readonly jointNames: string[];
  readonly parents: Int32Array;
  /** glTF node index (or BVH joint order) of each joint. */
  readonly sourceIndices: Int32Array;
  readonly meshCount: number;
  readonly skinCount: number;
  readonly units: string;
  readonly unitScale: number;
  readonly hasHumanoidHint: boolean;
  readonly warnings: string[];
  readonly clips: ClipInfo[];
  /** Pose written by sampleClip() (rest pose at first): x y z w per joint. Heap views. */
  readonly localRotations: Float32Array;
  readonly localTranslations: Float32Array;
  readonly localScales: Float32Array;
  sampleClip(index: number, time: number): void;
  /** A copy of clip `index` in C++ memory (delete() it). */
  clip(index: number): Clip;
  /** Frees the C++ memory. The object is unusable afterwards. */
  delete(): void;
}

/** An animation clip in C++ memory. Call delete() when done. */
export class Clip implements ClipInfo {
  readonly name: string;
  readonly duration: number;
  readonly frameRate: number;
  readonly frameCount: number;
  /** Frees the C++ memory. */
  delete(): void;
}

/** A character ready for retargeting. Call delete() when done. */
export class Character {
  readonly name: string;
  readonly jointCount: number;
  readonly jointNames: string[];
  readonly parents: Int32Array;
  readonly height: number;
  readonly hipsHeight: number;
  /** Where the body surface calibration came from: "skin", "measurements", "bones", "file". */
  readonly surfaceSource: string;
  /** Canonical bone name -> joint index. */
  readonly humanoid: Record<string, number>;
  /** Canonical bone name -> joint index, optional bones resolved to a present joint. */
  readonly resolvedJoints: Record<string, number>;
  readonly capsuleRadii: Float32Array;
  /** Frees the C++ memory (a Retargeter built from it keeps its own reference). */
  delete(): void;
}

export interface SurfaceDebug {
  trunkVerticesWorld: Float32Array;  // 3 per trunk vertex
  trunkTriangles: Uint32Array;       // 3 vertex ids per triangle
  capsuleStartWorld: Float32Array;   // 3 per capsule (8)
  capsuleEndWorld: Float32Array;
  capsuleRadius: Float32Array;       // 1 per capsule
}

export interface RetargetDebug {
  referencePointCount: number;
  referencePoints: {
    sourceWorld: Float32Array;     // 3 per point
    targetWorld: Float32Array;     // 3 per point
    candidateWorld: Float32Array;  // 3 per point: the joint position it proposes
    importance: Float32Array;      // normalised importance
    joint: Int32Array;             // egocentric joint 0..7
    element: Int32Array;           // surface element id
  };
  targetPositionWorld: Float32Array;  // 8 x 3
  solvedPositionWorld: Float32Array;  // 8 x 3
  planeCount: number;
  planes: {
    pointWorld: Float32Array;   // 3 per plane
    normalWorld: Float32Array;  // 3 per plane
    sigma: Float32Array;        // relaxation
    constrainedSegment: Int32Array;
    referenceSegment: Int32Array;
  };
  sourceSurface: SurfaceDebug;
  targetSurface: SurfaceDebug;
}

export interface ContactMetrics {
  contactCount: number;
  /** Mean over the joints in contact of |dTarget/hTarget - dSource/hSource|; null if none. */
  meanContactError: number | null;
  maxContactError: number;
  trunkPenetration: number;    // metres added by retargeting
  capsulePenetration: number;  // metres added by retargeting
  orderViolations: number;     // of the 48 planes
  /** Per egocentric joint (hands, elbows, feet, knees): touching on the source. */
  inContact: Uint8Array;
  /** The surface element it touches (-1 none). */
  element: Int32Array;
  /** Gap of the limb's surface to that element, metres (negative inside). */
  sourceGap: Float32Array;
  targetGap: Float32Array;
  /** targetGap / target height - sourceGap / source height: > 0 floats off, < 0 sinks in. */
  gapChange: Float32Array;
  /** The frame measured on the skins (docs/evaluation.md "Contact on the skin"). */
  skin: SkinContactMetrics;
}

export interface SkinContactMetrics {
  /** Source part pairs within 1 cm (hand, forearm or foot against another part). */
  contacts: number;
  /** Of them, measured on the target (it has skin on both parts). */
  measured: number;
  /** Target gap <= 1.5 % of its height and depth <= 1 cm beyond the source's own. */
  kept: number;
  maxGap: number;         // share of the target height
  maxExtraDepth: number;  // metres beyond the source's depth
  /** false: that side is measured on its crude body surface (e.g. a BVH source). */
  sourceIsSkin: boolean;
  targetIsSkin: boolean;
}

/** Source -> target retargeter. Call delete() when done. */
export class Retargeter {
  readonly source: { name: string; jointCount: number };
  readonly target: { name: string; jointCount: number };
  readonly sourceRootJoint: number;
  readonly targetRootJoint: number;
  readonly debugEnabled: boolean;
  /** The options it was made with (every field). */
  readonly options: RetargetOptions;
  mode: RetargetMode;
  /** Preallocated heap views: write the inputs, read the outputs. */
  readonly sourceLocalRotations: Float32Array;
  readonly sourceLocalTranslations: Float32Array;
  readonly sourceLocalScales: Float32Array;
  readonly sourceRootTranslation: Float32Array;
  readonly targetLocalRotations: Float32Array;
  readonly targetLocalTranslations: Float32Array;
  readonly targetLocalScales: Float32Array;
  readonly targetRootTranslation: Float32Array;
  /** One frame; no allocation. Arguments (optional) are copied into the input views first. */
  /** frameSeconds: time since the previous frame, for the foot planting (default: the step
   * between the last two sampled times, else 1/30). */
  retarget(sourceLocalRotations?: Float32Array, sourceRootTranslation?: Float32Array,
           frameSeconds?: number): void;
  /** Forgets the foot planting's past frames (its only temporal state): call it on a seek. */
  reset(): void;
  /** Whether the heel or toe of foot `side` (0 left, 1 right) is planted on the last frame. */
  footPlanted(side: number): boolean;
  sampleSource(asset: Asset, clipIndex: number, time: number): void;
  /** Fills the inputs from a clip on the source skeleton at `time` seconds. */
  sampleClip(clip: Clip, time: number): void;
  retargetAt(asset: Asset, clipIndex: number, time: number, frameSeconds?: number): void;
  retargetClip(clip: Clip): Clip;
  /** Mean normalised contact error of the last frame, null when nothing touches. */
  contactError(): number | null;
  /** Contact metrics of the last frame (a reused object). */
  contactMetrics(): ContactMetrics;
  /** Views valid until the next retarget(). */
  debug(): RetargetDebug;
  /** Frees the C++ memory. */
  delete(): void;
}
