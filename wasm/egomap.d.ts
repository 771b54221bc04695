// Types of wasm/egomap.js (the egomap WebAssembly API). See wasm/README.md.

export interface CreateEgomapOptions {
  /** An Emscripten module factory to use instead of the bundled build. */
  moduleFactory?: (args: object) => Promise<unknown>;
  /** The .wasm bytes (Node reads them itself when omitted). */
  wasmBinary?: Uint8Array | ArrayBuffer;
  /** Browser: URL of egomap_wasm.wasm when it is not next to egomap_wasm.mjs. */
  wasmUrl?: string;
}

/** Loads the module. Rejects if the wasm cannot be instantiated. */
export function createEgomap(options?: CreateEgomapOptions): Promise<Egomap>;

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

export interface CreateRetargeterOptions {
  mode?: RetargetMode;
  /** Fill debug() every frame (default true). */
  debug?: boolean;
  /** Scale the gap between the limb's surface and the body, not the joint centre (default true;
   * docs/choices.md "Surface gap"). */
  surfaceGap?: boolean;
  /** Keep the upper arms' outer half out of the trunk (default true; docs/choices.md
   * "Trunk clearance"). */
  trunkClearance?: boolean;
  /** Take a touching hand's or foot's distance to the element it touches from that element's own
   * candidate (default true; docs/choices.md "Contact anchoring"). */
  contactAnchor?: boolean;
  /** Refine the two arms together after the limb IK: capsules of different arms no deeper into
   * each other than on the source, crossed forearms in order, a hand on the other arm at its
   * anchored distance (default true; docs/choices.md "Arm pair refinement"). */
  armPair?: boolean;
  /** Fraction of the way the capsules move between passes, in (0, 1] (default 0.5;
   * docs/choices.md "Passes"). */
  passStep?: number;
  /** Entries below this share of a joint's importance sum are left out of the blend, in [0, 0.5)
   * (default 1e-4, a fifth off a frame; 0 blends every entry, as the paper; docs/choices.md
   * "Importance cutoff"). */
  importanceCutoff?: number;
  /** The floor as an element for the feet, online foot planting and stride-scaled root motion
   * (default true; docs/choices.md "Floor and foot planting"). The retargeter's only temporal
   * state: Retargeter.reset() forgets it. */
  footPlanting?: boolean;
  /** Legs far from every element follow the base retarget (default true; docs/choices.md "Legs
   * away from contact"). */
  legsFollowSource?: boolean;
}

export interface WriteGlbOptions {
  includeMeshes?: boolean;
}

export class Egomap {
  /** The raw Embind module. */
  readonly module: unknown;
  /** VRM 1.0 canonical bone names in the core's HumanBone order. */
  readonly humanBoneNames: string[];
  /** The 8 limb segments (capsules) in LimbSegment order. */
  readonly limbSegmentNames: string[];
  /** Fixed trunk/head mesh: 3 vertex ids per triangle. */
  readonly trunkTriangles: Uint32Array;
  readonly trunkVertexCount: number;
  /** Throws Error (the core's message, e.g. "not a humanoid: missing leftLowerArm") on bad input. */
  loadAsset(bytes: Uint8Array | ArrayBuffer, format?: string, name?: string): Asset;
  buildCharacter(asset: Asset, options?: BuildCharacterOptions): Character;
  createRetargeter(source: Character, target: Character,
                   options?: CreateRetargeterOptions): Retargeter;
  /** Clip `clipIndex` of `motion` on the same-named joints of `character` (CLI --motion). */
  remapClip(motion: Asset, clipIndex: number, character: Character): Clip;
  /** A .glb of the asset (nodes, skins, meshes) with the given clips. */
  writeGlb(asset: Asset, clips?: Clip[], options?: WriteGlbOptions): Uint8Array;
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
}

/** Source -> target retargeter. Call delete() when done. */
export class Retargeter {
  readonly source: { name: string; jointCount: number };
  readonly target: { name: string; jointCount: number };
  readonly sourceRootJoint: number;
  readonly targetRootJoint: number;
  readonly debugEnabled: boolean;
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
