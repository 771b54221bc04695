// Characters of the page as three.js rigs: a file's bytes become a three.js object (GLTFLoader for
// glTF / VRM with meshes, a THREE.Bone hierarchy for skeleton-only files such as BVH) and an egomap
// character built from that object by the adapter (egomap/three ThreeCharacter). The file itself is
// read once by egomap too: it validates the file with the CLI's messages and gives the humanoid map
// the file path finds (a VRM's humanoid bones), so the page maps the rig as `egomap retarget` maps
// the file.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import * as SkeletonUtils from 'three/addons/utils/SkeletonUtils.js';
import { ThreeCharacter } from 'egomap/three';

const gltfLoader = new GLTFLoader();

export function baseName(path) {
  return path.replace(/^.*[\\/]/, '').replace(/\.[^.]+$/, '');
}

function parseGltf(bytes) {
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  return new Promise((resolve, reject) => gltfLoader.parse(buffer, '', resolve, reject));
}

// Bones with the file's rest pose and a SkeletonHelper, for files without a mesh.
function stickFigure(asset, color) {
  const group = new THREE.Group();
  const bones = asset.jointNames.map((name) => Object.assign(new THREE.Bone(), { name }));
  const r = asset.localRotations;
  const t = asset.localTranslations;
  const s = asset.localScales;
  bones.forEach((bone, i) => {
    bone.quaternion.fromArray(r, 4 * i);
    bone.position.fromArray(t, 3 * i);
    bone.scale.fromArray(s, 3 * i);
    (asset.parents[i] >= 0 ? bones[asset.parents[i]] : group).add(bone);
  });
  const helper = new THREE.SkeletonHelper(group);
  helper.material = new THREE.LineBasicMaterial({ color, depthTest: false, transparent: true });
  helper.renderOrder = 3;
  group.add(helper);
  return group;
}

// The humanoid map the file path finds, as canonical bone -> three.js object name (GLTFLoader
// sanitises node names the way PropertyBinding does).
function fileMapping(egomap, asset, name) {
  const character = egomap.buildCharacter(asset, { name });
  try {
    const mapping = {};
    for (const [bone, joint] of Object.entries(character.humanoid)) {
      mapping[bone] = THREE.PropertyBinding.sanitizeNodeName(character.jointNames[joint]);
    }
    return mapping;
  } finally {
    character.delete();
  }
}

/** A loaded character file: the three.js object (`root`) and its egomap character (`rig`). */
export class PageRig {
  static async load(egomap, name, bytes) {
    const asset = egomap.loadAsset(bytes, '', name);
    try {
      const mapping = fileMapping(egomap, asset, name);
      const meshed = asset.meshCount > 0 && asset.format !== 'bvh';
      const root = meshed ? (await parseGltf(bytes)).scene : stickFigure(asset, 0xffc857);
      // Mapped on the file's names; when sanitising changed a name, the rig's own name search.
      const names = new Set();
      root.traverse((o) => names.add(o.name));
      const usable = Object.values(mapping).every((n) => names.has(n));
      const rig = new ThreeCharacter(egomap, root, { name, mapping: usable ? mapping : undefined });
      return new PageRig(egomap, name, bytes, root, rig, usable ? mapping : undefined, meshed);
    } finally {
      asset.delete();
    }
  }

  constructor(egomap, name, bytes, root, rig, mapping, meshed) {
    this.egomap = egomap;
    this.name = name;
    this.bytes = bytes;  // kept for downloads (files.js)
    this.root = root;
    this.rig = rig;
    this.mapping = mapping;
    this.meshed = meshed;
    this.height = rig.character.height;
    // The turn about +Y that makes the body face the camera (+Z): glTF characters face +Z already,
    // VRM 0.x and some exports face -Z. The rig's frame is its root, so turning the root (or a
    // group above it) changes only what is drawn, not the retargeting.
    const forward = rig.character.forward;
    this.facingTurn = -Math.atan2(forward[0], forward[2]);
  }

  /**
   * A copy drawn as the baseline ghost: a flat, see-through colour that stays visible where it
   * leaves the solid model, and its own egomap character (the same rig in the same rest pose).
   */
  ghost(color) {
    const materials = [];
    let root;
    if (this.meshed) {
      root = SkeletonUtils.clone(this.root);
    } else {
      // A SkeletonHelper cannot be cloned: copy the bones and give them their own helper.
      root = new THREE.Group();
      for (const child of this.root.children) if (child.isBone) root.add(child.clone(true));
      root.add(new THREE.SkeletonHelper(root));
    }
    root.traverse((object) => {
      if (object.isSkeletonHelper) {
        object.material = new THREE.LineBasicMaterial({ color, depthTest: false,
          transparent: true });
        return;
      }
      if (!object.isMesh) return;
      // Pushed back in depth: where it coincides with the solid model it is hidden, so what
      // shows is where the baseline pose leaves the egocentric one.
      const ghost = new THREE.MeshLambertMaterial({ color, emissive: color,
        emissiveIntensity: 0.35, transparent: true, opacity: 0.55, depthWrite: false,
        polygonOffset: true, polygonOffsetFactor: 2, polygonOffsetUnits: 8 });
      object.material = ghost;
      object.renderOrder = 2;
      materials.push(ghost);
    });
    const rig = new ThreeCharacter(this.egomap, root, { name: `${this.name} (baseline)`,
      mapping: this.mapping });
    return { root, rig, materials };
  }
}

export function disposeObject(root) {
  root.removeFromParent();
  root.traverse((object) => {
    if (object.geometry) object.geometry.dispose();
    const materials = object.material ? [].concat(object.material) : [];
    for (const m of materials) {
      for (const key of Object.keys(m)) if (m[key] && m[key].isTexture) m[key].dispose();
      m.dispose();
    }
  });
}
