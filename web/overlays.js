// Debug overlays of one retargeted character, drawn from Retargeter.debug() views: reference
// points (spheres coloured by normalised importance), lines to the joint positions they propose,
// the egocentric planes (quads coloured by relaxation σ), the limb capsules and the trunk/head
// mesh as wireframes, and the egocentric joint targets. The counts come from the module (egomap
// limbSegmentNames, egocentricJointCount, trunk topology); the point and plane buffers grow to
// what the debug data reports, else everything is allocated once.
import * as THREE from 'three';

export const OVERLAY_KINDS = ['referencePoints', 'lines', 'planes', 'capsules', 'trunk', 'targets'];

// Scratch objects, shared by every overlay (never kept across calls).
const _position = new THREE.Vector3();
const _normal = new THREE.Vector3();
const _axis = new THREE.Vector3();
const _quaternion = new THREE.Quaternion();
const _scale = new THREE.Vector3();
const _matrix = new THREE.Matrix4();
const _color = new THREE.Color();
const _zAxis = new THREE.Vector3(0, 0, 1);
const _yAxis = new THREE.Vector3(0, 1, 0);

const INITIAL_POINTS = 1024;
const INITIAL_PLANES = 48;

/** Blue (0) -> green -> red (1). */
export function importanceColor(t, target) {
  return target.setHSL((2 / 3) * (1 - Math.min(1, Math.max(0, t))), 0.9, 0.55);
}
/** Red (σ = 0, strict) -> yellow -> green (σ = 1, relaxed). */
export function sigmaColor(sigma, target) {
  return target.setHSL((1 / 3) * Math.min(1, Math.max(0, sigma)), 0.85, 0.5);
}

export class CharacterOverlays {
  /** egomap: the module API (createEgomap()), for the element counts and the trunk topology. */
  constructor(egomap, height) {
    this.group = new THREE.Group();
    this.group.name = 'overlays';
    const size = Math.max(0.5, height || 1.6);
    this.size = size;
    this.jointCount = egomap.egocentricJointCount;
    this.capsuleCount = egomap.limbSegmentNames.length;
    this._perJointMax = new Float32Array(this.jointCount);
    this.visible = Object.fromEntries(OVERLAY_KINDS.map((k) => [k, false]));
    this.counts = Object.fromEntries(OVERLAY_KINDS.map((k) => [k, 0]));
    this._disposables = [];
    const keep = (x) => { this._disposables.push(x); return x; };

    // Reference points: one instanced sphere mesh with per-instance colours.
    this.pointGeometry = keep(new THREE.SphereGeometry(0.006 * size, 8, 6));
    this.pointMaterial = keep(new THREE.MeshBasicMaterial());
    this.points = this._instanced(this.pointGeometry, this.pointMaterial, INITIAL_POINTS);

    // Lines from reference points to the joint positions they propose.
    this.lineGeometry = keep(new THREE.BufferGeometry());
    this._lineBuffer(INITIAL_POINTS);
    this.lines = new THREE.LineSegments(this.lineGeometry, keep(new THREE.LineBasicMaterial({
      color: 0xffffff, transparent: true, opacity: 0.25, depthWrite: false })));
    this.lines.frustumCulled = false;

    // Egocentric planes: small translucent quads.
    this.planeGeometry = keep(new THREE.PlaneGeometry(0.05 * size, 0.05 * size));
    this.planeMaterial = keep(new THREE.MeshBasicMaterial({ transparent: true, opacity: 0.45,
      side: THREE.DoubleSide, depthWrite: false }));
    this.planes = this._instanced(this.planeGeometry, this.planeMaterial, INITIAL_PLANES);

    // Capsules: one wireframe per limb segment, rebuilt only when a radius or length changes
    // noticeably.
    this.capsuleMaterial = keep(new THREE.MeshBasicMaterial({ color: 0x66e0ff, wireframe: true,
      transparent: true, opacity: 0.35 }));
    this.capsules = [];
    for (let i = 0; i < this.capsuleCount; i++) {
      const mesh = new THREE.Mesh(new THREE.BufferGeometry(), this.capsuleMaterial);
      mesh.userData.radius = -1;
      mesh.userData.length = -1;
      mesh.frustumCulled = false;
      this.capsules.push(mesh);
    }
    this.capsuleGroup = new THREE.Group();
    this.capsuleGroup.add(...this.capsules);

    // Trunk/head crude mesh.
    const trunkGeometry = keep(new THREE.BufferGeometry());
    this.trunkPositions = new Float32Array(egomap.trunkVertexCount * 3);
    trunkGeometry.setAttribute('position',
      new THREE.BufferAttribute(this.trunkPositions, 3).setUsage(THREE.DynamicDrawUsage));
    trunkGeometry.setIndex(new THREE.BufferAttribute(new Uint32Array(egomap.trunkTriangles), 1));
    this.trunk = new THREE.Mesh(trunkGeometry, keep(new THREE.MeshBasicMaterial({
      color: 0xfff27a, wireframe: true, transparent: true, opacity: 0.5 })));
    this.trunk.frustumCulled = false;

    // The egocentric joint targets.
    this.targets = new THREE.InstancedMesh(keep(new THREE.OctahedronGeometry(0.018 * size)),
      keep(new THREE.MeshBasicMaterial({ color: 0xff40ff, wireframe: true })), this.jointCount);
    this.targets.count = 0;
    this.targets.frustumCulled = false;

    this.objects = { referencePoints: this.points, lines: this.lines, planes: this.planes,
      capsules: this.capsuleGroup, trunk: this.trunk, targets: this.targets };
    for (const kind of OVERLAY_KINDS) {
      this.objects[kind].visible = false;
      this.group.add(this.objects[kind]);
    }
  }

  _instanced(geometry, material, capacity) {
    const mesh = new THREE.InstancedMesh(geometry, material, capacity);
    mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
    mesh.setColorAt(0, _color.set(1, 1, 1));
    mesh.count = 0;
    mesh.frustumCulled = false;
    return mesh;
  }

  _lineBuffer(capacity) {
    this.lineCapacity = capacity;
    this.linePositions = new Float32Array(capacity * 6);
    this.lineGeometry.setAttribute('position',
      new THREE.BufferAttribute(this.linePositions, 3).setUsage(THREE.DynamicDrawUsage));
    this.lineGeometry.setDrawRange(0, 0);
  }

  // A bigger instanced mesh in place of `key`'s (rare: only when the debug data outgrows it).
  _grow(key, kind, capacity) {
    const old = this[key];
    const mesh = this._instanced(old.geometry, old.material, capacity);
    mesh.visible = old.visible;
    this.group.remove(old);
    old.dispose();
    this.group.add(mesh);
    this[key] = mesh;
    this.objects[kind] = mesh;
  }

  setVisible(kind, visible) {
    this.visible[kind] = !!visible;
    this.objects[kind].visible = !!visible;
    if (!visible) this.counts[kind] = 0;
  }

  /** Updates every visible overlay from a RetargetDebug (views on the wasm heap). */
  update(debug) {
    const v = this.visible;
    const rp = debug.referencePoints;
    const n = debug.referencePointCount;
    if (n > this.points.instanceMatrix.count) this._grow('points', 'referencePoints', 2 * n);
    if (n > this.lineCapacity) this._lineBuffer(2 * n);
    const perJointMax = this._perJointMax;
    if (v.referencePoints || v.lines) {
      // Importance is normalised per egocentric joint; colour by its share of the joint's max.
      perJointMax.fill(0);
      for (let i = 0; i < n; i++) {
        const j = rp.joint[i];
        if (rp.importance[i] > perJointMax[j]) perJointMax[j] = rp.importance[i];
      }
    }
    if (v.referencePoints) {
      for (let i = 0; i < n; i++) {
        _position.fromArray(rp.targetWorld, 3 * i);
        _matrix.makeTranslation(_position.x, _position.y, _position.z);
        this.points.setMatrixAt(i, _matrix);
        const max = perJointMax[rp.joint[i]];
        this.points.setColorAt(i, importanceColor(max > 0 ? rp.importance[i] / max : 0, _color));
      }
      this.points.count = n;
      this.points.instanceMatrix.needsUpdate = true;
      if (this.points.instanceColor) this.points.instanceColor.needsUpdate = true;
      this.counts.referencePoints = n;
    }
    if (v.lines) {
      let segments = 0;
      for (let i = 0; i < n; i++) {
        // Lines only for points that matter, so the picture stays readable.
        const max = perJointMax[rp.joint[i]];
        if (max <= 0 || rp.importance[i] < 0.05 * max) continue;
        const o = 6 * segments;
        for (let k = 0; k < 3; k++) {
          this.linePositions[o + k] = rp.targetWorld[3 * i + k];
          this.linePositions[o + 3 + k] = rp.candidateWorld[3 * i + k];
        }
        segments++;
      }
      this.lines.geometry.setDrawRange(0, 2 * segments);
      this.lines.geometry.attributes.position.needsUpdate = true;
      this.counts.lines = segments;
    }
    if (v.planes) {
      const planes = debug.planeCount;
      if (planes > this.planes.instanceMatrix.count) this._grow('planes', 'planes', planes);
      for (let i = 0; i < planes; i++) {
        _position.fromArray(debug.planes.pointWorld, 3 * i);
        _normal.fromArray(debug.planes.normalWorld, 3 * i);
        if (_normal.lengthSq() < 1e-12) _normal.copy(_zAxis);
        _quaternion.setFromUnitVectors(_zAxis, _normal.normalize());
        _scale.set(1, 1, 1);
        _matrix.compose(_position, _quaternion, _scale);
        this.planes.setMatrixAt(i, _matrix);
        this.planes.setColorAt(i, sigmaColor(debug.planes.sigma[i], _color));
      }
      this.planes.count = planes;
      this.planes.instanceMatrix.needsUpdate = true;
      if (this.planes.instanceColor) this.planes.instanceColor.needsUpdate = true;
      this.counts.planes = planes;
    }
    const surface = debug.targetSurface;
    if (v.capsules) {
      let drawn = 0;
      for (let i = 0; i < this.capsuleCount; i++) {
        const mesh = this.capsules[i];
        _position.fromArray(surface.capsuleStartWorld, 3 * i);
        _axis.fromArray(surface.capsuleEndWorld, 3 * i).sub(_position);
        const length = _axis.length();
        const radius = surface.capsuleRadius[i];
        if (!(radius > 0) || !(length > 0)) {
          mesh.visible = false;
          continue;
        }
        if (Math.abs(radius - mesh.userData.radius) > 1e-3 ||
            Math.abs(length - mesh.userData.length) > 0.01 * length) {
          mesh.geometry.dispose();
          mesh.geometry = new THREE.CapsuleGeometry(radius, length, 3, 10);
          mesh.userData.radius = radius;
          mesh.userData.length = length;
        }
        // CapsuleGeometry is centred on its +Y axis: place it at the axis midpoint.
        mesh.position.copy(_position).addScaledVector(_axis, 0.5);
        mesh.quaternion.setFromUnitVectors(_yAxis, _axis.normalize());
        mesh.visible = true;
        drawn++;
      }
      this.counts.capsules = drawn;
    }
    if (v.trunk) {
      this.trunkPositions.set(surface.trunkVerticesWorld);
      this.trunk.geometry.attributes.position.needsUpdate = true;
      this.counts.trunk = surface.trunkTriangles.length / 3;
    }
    if (v.targets) {
      for (let i = 0; i < this.jointCount; i++) {
        _position.fromArray(debug.targetPositionWorld, 3 * i);
        _matrix.makeTranslation(_position.x, _position.y, _position.z);
        this.targets.setMatrixAt(i, _matrix);
      }
      this.targets.count = this.jointCount;
      this.targets.instanceMatrix.needsUpdate = true;
      this.counts.targets = this.jointCount;
    }
  }

  dispose() {
    this.group.removeFromParent();
    for (const d of this._disposables) d.dispose();
    for (const mesh of this.capsules) mesh.geometry.dispose();
    this.points.dispose();
    this.planes.dispose();
    this.targets.dispose();
  }
}
