// Types of the egomap three.js adapter (src/three.js). `three` is a peer dependency;
// @pixiv/three-vrm is not needed (a VRM is recognised by its shape, VrmLike).
import type { AnimationClip, Object3D, SkinnedMesh } from 'three';
import type {
  Character, Clip, ContactMetrics, Egomap, ExportedFiles, ExportOptions, OutputFormat, RetargetFile,
  RetargetMode, RetargetOptions, Retargeter, RigArrays,
} from './index.js';

/** The part of a @pixiv/three-vrm `VRM` the adapter uses. */
export interface VrmLike {
  scene: Object3D;
  humanoid: {
    getRawBoneNode?(name: string): Object3D | null | undefined;
    humanBones?: Record<string, { node: Object3D } | undefined>;
  };
}

/** A three.js rig: a root as GLTFLoader gives it (gltf.scene), one SkinnedMesh, or a VRM. */
export type ThreeRig = Object3D | SkinnedMesh | VrmLike;

export interface ThreeCharacterOptions {
  name?: string;
  /** Canonical (VRM 1.0) bone name -> three.js object name, e.g. {hips: 'mixamorigHips'}. */
  mapping?: Record<string, string>;
  /** Appendix Table 1 measurements in metres, for rigs without skinned geometry. */
  measurements?: Record<string, number>;
}

export function isVrm(object: unknown): object is VrmLike;
/** A VRM's humanoid bone map as an egomap mapping (VRM bone name -> node name). */
export function vrmHumanoidMapping(vrm: VrmLike,
                                   nameOf?: (node: Object3D) => string): Record<string, string>;
/** The arrays the adapter hands to Egomap.buildCharacterFromRig (joints + skinned meshes in the
 * current pose, which becomes the bind pose). */
export function rigArrays(rig: ThreeRig, mapping?: Record<string, string>): RigArrays;

/** An egomap character built from a three.js rig. Call dispose() when done. */
export class ThreeCharacter {
  constructor(egomap: Egomap, rig: ThreeRig, options?: ThreeCharacterOptions);
  readonly object: Object3D;
  readonly vrm: VrmLike | null;
  readonly character: Character;
  /** Joint index -> three.js object. */
  readonly objects: Object3D[];
  /** Joints written on a target: bones and humanoid-mapped joints. */
  readonly driven: number[];
  /** Joint index of the hips, -1 if none. */
  readonly rootJoint: number;
  readonly restRotations: Float32Array;
  readonly restTranslations: Float32Array;
  /** The object of a canonical bone (e.g. 'leftHand'), or null. */
  boneObject(bone: string): Object3D | null;
  /** Writes a pose in the character's terms (x y z w and translation per joint) into the rig. */
  setPose(localRotations: Float32Array, localTranslations?: Float32Array): void;
  dispose(): void;
}

/** The adapter's own options and every retargeting option of the core (RetargetOptions, with
 * the core's defaults when left out). */
export interface ThreeRetargeterOptions extends Partial<RetargetOptions> {
  sourceMapping?: Record<string, string>;
  targetMapping?: Record<string, string>;
  sourceMeasurements?: Record<string, number>;
  targetMeasurements?: Record<string, number>;
  /** Write the target hips' translation (default true). */
  writeRootTranslation?: boolean;
}

export interface RetargetClipOptions {
  /** Sampling rate of the new clip (default 30). */
  fps?: number;
  /** Name of the new clip (default `${clip.name}_retargeted`). */
  name?: string;
}

/** Source rig -> target rig, frame by frame. Call dispose() when done. */
export class ThreeRetargeter {
  constructor(egomap: Egomap, source: ThreeRig | ThreeCharacter, target: ThreeRig | ThreeCharacter,
              options?: ThreeRetargeterOptions);
  readonly egomap: Egomap;
  readonly source: ThreeCharacter;
  readonly target: ThreeCharacter;
  /** The underlying WebAssembly retargeter (debug(), views). */
  readonly retargeter: Retargeter;
  mode: RetargetMode;
  writeRootTranslation: boolean;
  /** Reads the source bones' local transforms, retargets, writes the target bones.
   * frameSeconds: time since the previous update (foot planting speeds; default 1/30). */
  update(frameSeconds?: number): void;
  /** Forgets the temporal state (foot planting): call after a seek, a loop or a new motion. */
  reset(): void;
  /** Poses the source from an egomap Clip on the source character at `time` s, retargets and
   * writes the target bones (the source bones get the sampled pose). */
  updateFromClip(clip: Clip, time: number): void;
  contactMetrics(options?: { skin?: boolean }): ContactMetrics;
  /** A new clip on the target's bone names (quaternion tracks + the hips' position), retargeted
   * from its start at 1/fps steps (the temporal state is reset before and after). */
  retargetClip(clip: AnimationClip, options?: RetargetClipOptions): AnimationClip;
  /** egomap retarget on the files with this retargeter's options: the CLI's document. */
  exportFiles(files: { source: RetargetFile; target: RetargetFile; motion?: RetargetFile | null },
              format?: OutputFormat,
              exportOptions?: ExportOptions & { clip?: string | number }): ExportedFiles;
  dispose(): void;
}
