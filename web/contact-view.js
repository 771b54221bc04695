// Skin contact at a glance: a marker on every egocentric joint (hand, elbow, foot, knee) that
// touches the body on the source, coloured by how the contact came out on the target (kept,
// floating off, sinking in), from Retargeter.contactMetrics() gapChange: the change of the limb
// surface's gap to the element it touches, as a share of the height (METHOD.md section 8).
import * as THREE from 'three';

/** |gapChange| up to this share of the height counts as kept (the 1 % of docs/evaluation.md). */
export const KEPT_SHARE = 0.01;

export const CONTACT_COLORS = { kept: 0x46d37a, floating: 0x4da3ff, sinking: 0xff5a4f };

export function contactState(gapChange) {
  if (gapChange > KEPT_SHARE) return 'floating';
  if (gapChange < -KEPT_SHARE) return 'sinking';
  return 'kept';
}

const _position = new THREE.Vector3();

/** Markers for one posed rig (a ThreeCharacter) and one retargeter's metrics. */
export class ContactMarkers {
  constructor(rig, jointBones, height) {
    this.rig = rig;
    this.group = new THREE.Group();
    this.group.name = 'contacts';
    this.bones = jointBones.map((bone) => rig.boneObject(bone));
    this.geometry = new THREE.SphereGeometry(0.03 * Math.max(0.5, height), 16, 12);
    this.materials = {};
    for (const [state, color] of Object.entries(CONTACT_COLORS)) {
      this.materials[state] = new THREE.MeshBasicMaterial({ color, transparent: true,
        opacity: 0.85, depthTest: false });
    }
    this.markers = this.bones.map(() => {
      const marker = new THREE.Mesh(this.geometry, this.materials.kept);
      marker.renderOrder = 4;
      marker.visible = false;
      this.group.add(marker);
      return marker;
    });
    this.states = this.bones.map(() => null);  // null: not in contact
    this.counts = { kept: 0, floating: 0, sinking: 0 };
  }

  /** Places the markers from `metrics` (contactMetrics() of the retargeter that posed the rig). */
  update(metrics, visible) {
    this.counts.kept = this.counts.floating = this.counts.sinking = 0;
    this.group.updateWorldMatrix(true, false);
    for (let j = 0; j < this.markers.length; j++) {
      const marker = this.markers[j];
      const bone = this.bones[j];
      if (!metrics || !metrics.inContact[j] || !bone) {
        marker.visible = false;
        this.states[j] = null;
        continue;
      }
      const state = contactState(metrics.gapChange[j]);
      this.states[j] = state;
      this.counts[state]++;
      marker.material = this.materials[state];
      marker.position.copy(this.group.worldToLocal(bone.getWorldPosition(_position)));
      marker.visible = visible;
    }
  }

  /**
   * The joint worth a close look: among the joints touching on the source, the hands first, then
   * the elbows (they carry the contacts of the motions), the one whose contact changed most in
   * either result (`metrics` and `other` are the two retargeters' metrics). -1 when none touches.
   */
  static focusJoint(metrics, other, jointCount) {
    if (!metrics) return -1;
    let best = -1;
    let bestScore = -1;
    for (let j = 0; j < jointCount; j++) {
      if (!metrics.inContact[j]) continue;
      // Core order: elbow, hand per arm, then knee, foot per leg.
      const arm = j < jointCount / 2;
      const rank = arm ? (j % 2 === 1 ? 2 : 1) : 0;
      const change = Math.abs(metrics.gapChange[j]) + (other ? Math.abs(other.gapChange[j]) : 0);
      const score = 10 * rank + Math.min(change, 1);
      if (score > bestScore) { bestScore = score; best = j; }
    }
    return best;
  }

  /** World position of joint `j` on this rig (null when it has no object). */
  jointPosition(j, out) {
    return j >= 0 && this.bones[j] ? this.bones[j].getWorldPosition(out) : null;
  }

  dispose() {
    this.group.removeFromParent();
    this.geometry.dispose();
    for (const m of Object.values(this.materials)) m.dispose();
  }
}

/**
 * A flat ring on the floor under each foot the foot planting holds (Retargeter.footPlanted;
 * docs/choices.md "Floor and foot planting"), for one posed rig.
 */
export class PlantMarkers {
  constructor(rig, height) {
    this.group = new THREE.Group();
    this.group.name = 'planted feet';
    this.feet = ['leftFoot', 'rightFoot'].map((bone) => rig.boneObject(bone));
    this.floorY = 0.002 * height;  // just above the floor plane, which is at the rig's y = 0
    this.geometry = new THREE.RingGeometry(0.035 * height, 0.05 * height, 24);
    this.geometry.rotateX(-Math.PI / 2);
    this.material = new THREE.MeshBasicMaterial({ color: 0xffa000, side: THREE.DoubleSide,
      transparent: true, opacity: 0.85, depthTest: false });
    this.rings = this.feet.map(() => {
      const ring = new THREE.Mesh(this.geometry, this.material);
      ring.renderOrder = 10;
      ring.visible = false;
      this.group.add(ring);
      return ring;
    });
    this.planted = 0;  // rings shown on the last update
  }

  /** retargeter: the egomap Retargeter that posed the rig this frame. */
  update(retargeter, visible) {
    this.planted = 0;
    this.group.updateWorldMatrix(true, false);
    this.rings.forEach((ring, side) => {
      const foot = this.feet[side];
      ring.visible = visible && !!foot && retargeter.footPlanted(side);
      if (!ring.visible) return;
      this.planted++;
      this.group.worldToLocal(foot.getWorldPosition(_position));
      ring.position.set(_position.x, this.floorY, _position.z);
    });
  }

  dispose() {
    this.group.removeFromParent();
    this.geometry.dispose();
    this.material.dispose();
  }
}
