// The egomap demo page: the performer plays a contact-rich motion and each target character is
// retargeted live in WebAssembly, drawn twice: egocentric result (solid) and baseline (ghost).
// See web/README.md. State for automation: window.egomapDemo.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import * as SkeletonUtils from 'three/addons/utils/SkeletonUtils.js';
import GUI from 'lil-gui';
import { createEgomap } from 'egomap';
import { CharacterOverlays, OVERLAY_KINDS } from './overlays.js';

const DEFAULT_TARGETS = ['child', 'alien', 'woman'];
const SPACING = 1.3;  // metres between characters
const MODES = ['both', 'egocentric', 'baseline'];

// Scratch objects at module scope: nothing is allocated per frame.
const _box = new THREE.Box3();
const _center = new THREE.Vector3();

const demo = {
  ready: false,
  error: null,
  frames: 0,
  msPerFrame: 0,
  fps: 0,
  time: 0,
  motion: null,
  characters: [],
  overlays: { referencePoints: 0, planes: 0, capsules: 0, lines: 0, trunk: 0, targets: 0 },
};
window.egomapDemo = demo;

const params = {
  motion: '',
  target: 'all',
  playing: true,
  time: 0,
  speed: 1,
  mode: 'both',
  surfaceGap: true,
  trunkClearance: true,
  contactAnchor: true,
  armPair: true,
  passStep: 0.5,
  footPlanting: true,
  dropAs: 'auto',
  download: () => downloadRetargeted(),
  openFile: () => fileInput.click(),
};

let egomap = null;
let renderer, scene, camera, controls, gui, motionController, timeController, targetController;
let overlayFolder = null;
const clock = new THREE.Clock();
const gltfLoader = new GLTFLoader();
const fileInput = Object.assign(document.createElement('input'), { type: 'file', multiple: true,
  accept: '.glb,.gltf,.vrm,.vrma,.bvh' });
let manifest = { characters: [], motions: [] };
const motionFiles = new Map();  // motion name -> {url} or {bytes}

// The source side: a character (performer) and the current motion clip on its skeleton.
const source = {
  asset: null, character: null, view: null, clip: null, motionAsset: null, ownsCharacter: false,
  overlays: null,
};
const targets = [];  // TargetRig

// ------------------------------------------------------------------------------------------
// Messages

const errorBox = document.getElementById('error');
const readout = document.getElementById('readout');

function showError(message) {
  demo.error = message;
  errorBox.textContent = message;
  errorBox.hidden = false;
  console.warn(`egomap demo: ${message}`);
}
function clearError() {
  demo.error = null;
  errorBox.hidden = true;
}

// ------------------------------------------------------------------------------------------
// Three.js views of egomap skeletons

function baseName(path) {
  return path.replace(/^.*[\\/]/, '').replace(/\.[^.]+$/, '');
}

async function parseGltf(bytes) {
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  return new Promise((resolve, reject) => gltfLoader.parse(buffer, '', resolve, reject));
}

// egomap joint i -> the three.js object of glTF node asset.sourceIndices[i].
function mapNodes(gltf, asset) {
  const byNode = new Map();
  gltf.scene.traverse((object) => {
    const association = gltf.parser.associations.get(object);
    if (association && association.nodes !== undefined && !byNode.has(association.nodes)) {
      byNode.set(association.nodes, object);
    }
  });
  return Array.from(asset.sourceIndices, (node) => byNode.get(node) || null);
}

// A copy of `root` whose objects correspond one to one (same traversal order).
function cloneWithMap(root, objects) {
  const copy = SkeletonUtils.clone(root);
  const originals = [];
  const copies = [];
  root.traverse((o) => originals.push(o));
  copy.traverse((o) => copies.push(o));
  const map = new Map(originals.map((o, i) => [o, copies[i]]));
  return { root: copy, objects: objects.map((o) => (o ? map.get(o) || null : null)) };
}

function makeGhost(root, color) {
  root.traverse((object) => {
    if (!object.isMesh) return;
    const materials = Array.isArray(object.material) ? object.material : [object.material];
    const ghosts = materials.map((m) => {
      const g = m.clone();
      g.transparent = true;
      g.opacity = 0.35;
      g.depthWrite = false;
      if (g.color) g.color.lerp(color, 0.6);
      return g;
    });
    object.material = Array.isArray(object.material) ? ghosts : ghosts[0];
    object.renderOrder = 2;
  });
}

// A bone hierarchy with a SkeletonHelper for files without a mesh (BVH, skeleton-only glb).
function makeStickFigure(jointNames, parents) {
  const group = new THREE.Group();
  const bones = jointNames.map((name) => Object.assign(new THREE.Bone(), { name }));
  bones.forEach((bone, i) => (parents[i] >= 0 ? bones[parents[i]] : group).add(bone));
  const helper = new THREE.SkeletonHelper(group);
  helper.material.linewidth = 2;
  const holder = new THREE.Group();
  holder.add(group, helper);
  return { root: holder, objects: bones };
}

function applyPose(objects, rotations, translations, scales) {
  for (let i = 0; i < objects.length; i++) {
    const o = objects[i];
    if (!o) continue;
    o.quaternion.fromArray(rotations, 4 * i);
    o.position.fromArray(translations, 3 * i);
    o.scale.fromArray(scales, 3 * i);
  }
}

function disposeObject(root) {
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

// A drawn character: an offset group holding the model (or its ghost) and its overlays.
async function makeView(bytes, asset, character) {
  if (asset.meshCount > 0 && asset.format !== 'bvh') {
    const gltf = await parseGltf(bytes);
    return { root: gltf.scene, objects: mapNodes(gltf, asset) };
  }
  return makeStickFigure(character.jointNames, character.parents);
}

// ------------------------------------------------------------------------------------------
// Planted-foot markers: a flat ring on the floor under each foot the planting holds.

function makePlantMarkers(height) {
  const group = new THREE.Group();
  group.name = 'planted feet';
  const geometry = new THREE.RingGeometry(0.035 * height, 0.05 * height, 24);
  geometry.rotateX(-Math.PI / 2);
  const material = new THREE.MeshBasicMaterial({ color: 0xffa000, side: THREE.DoubleSide,
    transparent: true, opacity: 0.85, depthTest: false });
  const rings = [0, 1].map(() => {
    const ring = new THREE.Mesh(geometry, material);
    ring.visible = false;
    ring.renderOrder = 10;
    group.add(ring);
    return ring;
  });
  return { group, rings };
}

const _footWorld = new THREE.Vector3();
function updatePlantMarkers(markers, retargeter, objects, character, enabled) {
  ['leftFoot', 'rightFoot'].forEach((bone, side) => {
    const ring = markers.rings[side];
    const joint = character.resolvedJoints[bone];
    ring.visible = enabled && joint !== undefined && objects[joint] && retargeter.footPlanted(side);
    if (!ring.visible) return;
    objects[joint].getWorldPosition(_footWorld);
    markers.group.worldToLocal(_footWorld);
    ring.position.set(_footWorld.x, 0.002 * character.height, _footWorld.z);
  });
}

// ------------------------------------------------------------------------------------------
// Targets

class TargetRig {
  constructor(name, bytes, asset, character, view) {
    this.name = name;
    this.bytes = bytes;
    this.asset = asset;
    this.character = character;
    this.group = new THREE.Group();
    this.group.name = name;
    this.ego = view;
    this.ghost = cloneWithMap(view.root, view.objects);
    makeGhost(this.ghost.root, new THREE.Color(0x7fb7ff));
    this.group.add(this.ego.root, this.ghost.root);
    this.overlays = new CharacterOverlays(egomap.trunkTriangles, egomap.trunkVertexCount,
      character.height);
    this.group.add(this.overlays.group);
    this.retargeters = { egocentric: null, baseline: null };
    this.ms = 0;
    this.lastTime = null;
    this.plantMarkers = makePlantMarkers(character.height);
    this.group.add(this.plantMarkers.group);
    this.contact = { egocentric: null, baseline: null };
  }

  rebuildRetargeters() {
    this.deleteRetargeters();
    this.retargeters.egocentric = egomap.createRetargeter(source.character, this.character,
      { mode: 'egocentric', debug: true, surfaceGap: params.surfaceGap,
        trunkClearance: params.trunkClearance, contactAnchor: params.contactAnchor,
        armPair: params.armPair, passStep: params.passStep, footPlanting: params.footPlanting });
    this.retargeters.baseline = egomap.createRetargeter(source.character, this.character,
      { mode: 'baseline', debug: true });
  }

  deleteRetargeters() {
    for (const key of Object.keys(this.retargeters)) {
      if (this.retargeters[key]) this.retargeters[key].delete();
      this.retargeters[key] = null;
    }
  }

  // Retargets the current source frame in both modes and poses both models.
  update(time) {
    const start = performance.now();
    // The foot planting remembers past frames: a seek, a loop or a pause starts it afresh.
    let frameSeconds = this.lastTime === null ? 0 : time - this.lastTime;
    const restart = !(frameSeconds > 0 && frameSeconds < 0.25);
    if (restart) frameSeconds = 1 / 30;
    this.lastTime = time;
    for (const mode of ['egocentric', 'baseline']) {
      const r = this.retargeters[mode];
      if (restart) r.reset();
      // Without a motion the source stays in its rest pose (the input views start there).
      if (source.clip) r.sampleClip(source.clip, time);
      r.retarget(undefined, undefined, frameSeconds);
    }
    this.ms = 0.5 * (performance.now() - start);  // per retargeted character
    const e = this.retargeters.egocentric;
    const b = this.retargeters.baseline;
    applyPose(this.ego.objects, e.targetLocalRotations, e.targetLocalTranslations,
      e.targetLocalScales);
    applyPose(this.ghost.objects, b.targetLocalRotations, b.targetLocalTranslations,
      b.targetLocalScales);
    this.contact.egocentric = e.contactError();
    this.contact.baseline = b.contactError();
    this.overlays.update((params.mode === 'baseline' ? b : e).debug());
    updatePlantMarkers(this.plantMarkers, e, this.ego.objects, this.character,
      params.footPlanting && params.mode !== 'baseline');
  }

  dispose() {
    this.deleteRetargeters();
    this.overlays.dispose();
    disposeObject(this.ghost.root);
    disposeObject(this.ego.root);
    this.group.removeFromParent();
    this.character.delete();
    this.asset.delete();
  }
}

async function addTarget(name, bytes, { select = false } = {}) {
  const asset = egomap.loadAsset(bytes, '', `${name}`);
  let character;
  try {
    character = egomap.buildCharacter(asset, { name });
  } catch (error) {
    asset.delete();
    throw error;
  }
  let rig;
  try {
    const view = await makeView(bytes, asset, character);
    rig = new TargetRig(name, bytes, asset, character, view);
    rig.rebuildRetargeters();
  } catch (error) {
    if (rig) rig.dispose();
    else { character.delete(); asset.delete(); }
    throw error;
  }
  const existing = targets.findIndex((t) => t.name === name);
  if (existing >= 0) targets.splice(existing, 1)[0].dispose();
  targets.push(rig);
  scene.add(rig.group);
  layout();
  refreshTargetPicker(select ? name : params.target);
  return rig;
}

function layout() {
  targets.forEach((t, i) => t.group.position.set(SPACING * (i + 1), 0, 0));
  const center = 0.5 * SPACING * targets.length;
  controls.target.set(center, 0.85, 0);
}

function visibleTargets() {
  return targets.filter((t) => params.target === 'all' || t.name === params.target);
}

// ------------------------------------------------------------------------------------------
// Source and motion

async function setSourceCharacter(name, bytes) {
  const asset = egomap.loadAsset(bytes, '', name);
  let character;
  try {
    character = egomap.buildCharacter(asset, { name });
  } catch (error) {
    asset.delete();
    throw error;
  }
  const view = await makeView(bytes, asset, character).catch((error) => {
    character.delete();
    asset.delete();
    throw error;
  });
  disposeSource();
  source.asset = asset;
  source.character = character;
  source.view = view;
  scene.add(view.root);
  // Until a motion is put on it, the new source stands in its rest pose.
  for (const t of targets) t.rebuildRetargeters();
}

function disposeSource() {
  if (source.clip) source.clip.delete();
  if (source.view) disposeObject(source.view.root);
  if (source.character) source.character.delete();
  if (source.asset) source.asset.delete();
  source.clip = source.view = source.character = source.asset = null;
}

// Puts a motion on the source: on the current source character when the joint names match (as
// `egomap retarget --motion` does), otherwise the motion file becomes the source character.
async function setMotion(name, bytes) {
  const motion = egomap.loadAsset(bytes, '', name);
  try {
    if (motion.clips.length === 0) throw new Error(`${name}: the file has no animation clip`);
    let clip = null;
    if (source.character) {
      try {
        clip = egomap.remapClip(motion, 0, source.character);
      } catch {
        clip = null;
      }
    }
    if (!clip) {
      await setSourceCharacter(name, bytes);
      clip = egomap.remapClip(motion, 0, source.character);
    }
    if (source.clip) source.clip.delete();
    source.clip = clip;
    for (const t of targets) t.rebuildRetargeters();
    demo.motion = name;
    params.time = 0;
    if (timeController) timeController.max(Math.max(clip.duration, 1e-3));
  } finally {
    motion.delete();
  }
}

// ------------------------------------------------------------------------------------------
// Files: shipped ones by URL, dropped ones by bytes

async function fetchBytes(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  return new Uint8Array(await response.arrayBuffer());
}

async function handleFile(file) {
  const bytes = new Uint8Array(await file.arrayBuffer());
  const extension = file.name.toLowerCase().replace(/^.*\./, '');
  const name = baseName(file.name);
  let kind = params.dropAs;
  if (kind === 'auto') {
    if (extension === 'bvh' || extension === 'vrma') kind = 'motion';
    else {
      // A glb with a mesh is a character; one with only clips is a motion.
      const probe = egomap.loadAsset(bytes, '', file.name);
      kind = probe.meshCount > 0 ? 'target' : probe.clips.length > 0 ? 'motion' : 'target';
      probe.delete();
    }
  }
  if (kind === 'motion') {
    await setMotion(file.name, bytes);
    motionFiles.set(name, { bytes });
    refreshMotionPicker(name);
  } else if (kind === 'source') {
    await setSourceCharacter(file.name, bytes);
    // Keep the current motion when its names fit the new source.
    const entry = motionFiles.get(params.motion);
    if (entry) await setMotion(params.motion, entry.bytes || await fetchBytes(entry.url));
  } else {
    await addTarget(name, bytes, { select: true });
  }
  demo.lastDrop = { name: file.name, kind, accepted: true };
}

async function handleFiles(files) {
  for (const file of files) {
    try {
      clearError();
      await handleFile(file);
    } catch (error) {
      demo.lastDrop = { name: file.name, accepted: false, message: error.message };
      showError(error.message);
    }
  }
  rebuildOverlayFolder();
}

function setupDragAndDrop() {
  const body = document.body;
  body.addEventListener('dragover', (event) => {
    event.preventDefault();
    body.classList.add('dragging');
  });
  body.addEventListener('dragleave', () => body.classList.remove('dragging'));
  body.addEventListener('drop', (event) => {
    event.preventDefault();
    body.classList.remove('dragging');
    const files = Array.from(event.dataTransfer ? event.dataTransfer.files : []);
    demo.pendingDrop = handleFiles(files);
  });
  fileInput.addEventListener('change', () => {
    demo.pendingDrop = handleFiles(Array.from(fileInput.files));
    fileInput.value = '';
  });
}

function downloadRetargeted() {
  const rig = visibleTargets()[0];
  if (!rig || !source.clip) return;
  try {
    clearError();
    const r = rig.retargeters[params.mode === 'baseline' ? 'baseline' : 'egocentric'];
    const clip = r.retargetClip(source.clip);
    let bytes;
    try {
      bytes = egomap.writeGlb(rig.asset, [clip]);
    } finally {
      clip.delete();
    }
    const url = URL.createObjectURL(new Blob([bytes], { type: 'model/gltf-binary' }));
    const link = Object.assign(document.createElement('a'), { href: url,
      download: `${rig.name}_${baseName(params.motion || 'motion')}_${r.mode}.glb` });
    link.click();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
    demo.lastDownload = { name: link.download, bytes: bytes.length };
  } catch (error) {
    showError(error.message);
  }
}

// ------------------------------------------------------------------------------------------
// Panel

function refreshMotionPicker(selected) {
  const names = Array.from(motionFiles.keys());
  if (selected) params.motion = selected;
  // lil-gui's options() replaces the controller: keep the new one.
  if (motionController) {
    motionController = motionController.options(names).name('motion').onChange(onMotionPicked);
    motionController.updateDisplay();
  }
}

async function onMotionPicked(name) {
  const entry = motionFiles.get(name);
  if (!entry) return;
  try {
    clearError();
    await setMotion(name, entry.bytes || await fetchBytes(entry.url));
  } catch (error) {
    showError(error.message);
  }
}

function refreshTargetPicker(selected) {
  params.target = selected || 'all';
  if (targetController) {
    targetController = targetController.options(['all', ...targets.map((t) => t.name)])
      .name('target').onChange(applyVisibility);
    targetController.updateDisplay();
  }
  applyVisibility();
}

function applyVisibility() {
  for (const t of targets) {
    const shown = params.target === 'all' || t.name === params.target;
    t.group.visible = shown;
    t.ego.root.visible = params.mode !== 'baseline';
    t.ghost.root.visible = params.mode !== 'egocentric';
  }
}

function rebuildOverlayFolder() {
  if (overlayFolder) overlayFolder.destroy();
  overlayFolder = gui.addFolder('Overlays (per character)');
  for (const t of targets) {
    const folder = overlayFolder.addFolder(t.name);
    const state = t.overlays.visible;
    for (const kind of OVERLAY_KINDS) {
      folder.add(state, kind).name(kind).onChange((v) => t.overlays.setVisible(kind, v)).listen();
    }
    folder.close();
  }
}

function setupGui() {
  gui = new GUI({ title: 'egomap' });
  const playback = gui.addFolder('Motion');
  motionController = playback.add(params, 'motion', []).name('motion');
  targetController = playback.add(params, 'target', ['all']).name('target');
  playback.add(params, 'playing').name('play').listen();
  timeController = playback.add(params, 'time', 0, 1, 0.001).name('scrub').listen()
    .onChange(() => { demo.scrubbed = true; });
  playback.add(params, 'speed', 0, 2, 0.05);
  playback.add(params, 'mode', MODES).onChange(applyVisibility);
  // docs/choices.md "Surface gap", "Trunk clearance", "Contact anchoring", "Arm pair refinement"
  // and "Passes": our extensions of the paper's method.
  const method = gui.addFolder('Method');
  const rebuild = () => { for (const t of targets) t.rebuildRetargeters(); };
  method.add(params, 'surfaceGap').name('surface gap').onChange(rebuild);
  method.add(params, 'trunkClearance').name('trunk clearance').onChange(rebuild);
  method.add(params, 'contactAnchor').name('contact anchor').onChange(rebuild);
  method.add(params, 'armPair').name('arm pair').onChange(rebuild);
  method.add(params, 'passStep', 0.1, 1, 0.05).name('pass step').onFinishChange(rebuild);
  method.add(params, 'footPlanting').name('foot planting').onChange(rebuild);
  const files = gui.addFolder('Files');
  files.add(params, 'dropAs', ['auto', 'target', 'source', 'motion']).name('drop as');
  files.add(params, 'openFile').name('open file…');
  files.add(params, 'download').name('download retargeted glb');
  rebuildOverlayFolder();
}

// ------------------------------------------------------------------------------------------
// Frame loop

let fpsFrames = 0;
let fpsStart = 0;
let readoutAt = 0;

function frame() {
  const dt = Math.min(clock.getDelta(), 0.1);
  if (source.clip && params.playing) {
    params.time += dt * params.speed;
    if (params.time > source.clip.duration) params.time = 0;
  }
  demo.time = params.time;
  if (source.character) {
    let total = 0;
    let count = 0;
    for (const t of visibleTargets()) {
      t.update(params.time);
      total += t.ms;
      count++;
    }
    demo.msPerFrame = count > 0 ? total / count : 0;
    // The source pose: the first target's egocentric retargeter sampled it.
    const first = targets.find((t) => t.retargeters.egocentric);
    if (first && source.view) {
      const r = first.retargeters.egocentric;
      applyPose(source.view.objects, r.sourceLocalRotations, r.sourceLocalTranslations,
        r.sourceLocalScales);
    }
    updateDemoState();
    demo.frames++;
  }
  renderer.render(scene, camera);
  controls.update();
  const now = performance.now();
  fpsFrames++;
  if (now - fpsStart > 1000) {
    demo.fps = (1000 * fpsFrames) / (now - fpsStart);
    fpsFrames = 0;
    fpsStart = now;
  }
  if (now - readoutAt > 250) {
    readoutAt = now;
    updateReadout();
  }
}

function updateDemoState() {
  const shown = visibleTargets();
  for (const key of Object.keys(demo.overlays)) demo.overlays[key] = 0;
  demo.characters.length = 0;
  for (const t of shown) {
    for (const key of Object.keys(demo.overlays)) {
      demo.overlays[key] += t.overlays.visible[key] ? t.overlays.counts[key] : 0;
    }
    for (const mode of ['egocentric', 'baseline']) {
      if (params.mode !== 'both' && params.mode !== mode) continue;
      demo.characters.push({ name: t.name, mode, msPerFrame: t.ms,
        contactError: t.contact[mode] });
    }
  }
}

function formatContact(value) {
  return value === null || value === undefined ? '   —  ' : `${(100 * value).toFixed(2)}%`;
}

function updateReadout() {
  if (!demo.ready) return;
  const lines = [
    `motion ${demo.motion || '—'}   t ${params.time.toFixed(2)} s   ${demo.fps.toFixed(0)} fps   ` +
      `${demo.msPerFrame.toFixed(3)} ms/frame/character (WASM)`,
    'character      ms/frame   contact error: egocentric   baseline',
  ];
  for (const t of visibleTargets()) {
    lines.push(`${t.name.padEnd(14)} ${t.ms.toFixed(3).padStart(8)}   ` +
      `${formatContact(t.contact.egocentric).padStart(26)}   ` +
      `${formatContact(t.contact.baseline).padStart(8)}`);
  }
  lines.push('contact error (METHOD 8): |d_target/h_target - d_source/h_source| where a source');
  lines.push('limb joint touches the body, mean over touching joints');
  readout.textContent = lines.join('\n');
}

// ------------------------------------------------------------------------------------------
// Start

function setupScene() {
  renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
  renderer.setSize(window.innerWidth, window.innerHeight);
  document.getElementById('viewport').appendChild(renderer.domElement);
  scene = new THREE.Scene();
  scene.background = new THREE.Color(0x1d2024);
  camera = new THREE.PerspectiveCamera(40, window.innerWidth / window.innerHeight, 0.05, 100);
  camera.position.set(2.6, 1.6, 6.2);
  controls = new OrbitControls(camera, renderer.domElement);
  controls.target.set(2.6, 0.85, 0);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x445566, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(3, 6, 5);
  scene.add(sun);
  const grid = new THREE.GridHelper(20, 40, 0x556070, 0x33383f);
  scene.add(grid);
  window.addEventListener('resize', () => {
    camera.aspect = window.innerWidth / window.innerHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(window.innerWidth, window.innerHeight);
  });
}

// The contact-rich default motion: one whose name says the hand goes to the mouth, else the first.
function pickDefaultMotion(motions) {
  const preferred = ['mouth', 'head', 'belly', 'hips', 'cross'];
  for (const word of preferred) {
    const m = motions.find((x) => x.name.toLowerCase().includes(word));
    if (m) return m;
  }
  return motions[0];
}

async function init() {
  setupScene();
  setupGui();
  setupDragAndDrop();
  egomap = await createEgomap();
  manifest = await (await fetch('/manifest.json')).json();
  for (const m of manifest.motions) motionFiles.set(m.name, { url: m.url });
  const performer = manifest.characters.find((c) => c.name === 'performer') ||
    manifest.characters[0];
  if (!performer) throw new Error('no shipped characters found in assets/characters');
  await setSourceCharacter(performer.name, await fetchBytes(performer.url));
  const motion = pickDefaultMotion(manifest.motions);
  if (motion) {
    await setMotion(motion.name, await fetchBytes(motion.url));
    refreshMotionPicker(motion.name);
  } else {
    refreshMotionPicker('');
  }
  let wanted = manifest.characters.filter((c) => DEFAULT_TARGETS.includes(c.name));
  if (wanted.length === 0) wanted = manifest.characters.filter((c) => c !== performer).slice(0, 3);
  for (const c of wanted) await addTarget(c.name, await fetchBytes(c.url));
  // Overlays on for the first target by default; the others are a click away.
  if (targets[0]) {
    for (const kind of ['referencePoints', 'lines', 'planes', 'capsules', 'targets']) {
      targets[0].overlays.setVisible(kind, true);
    }
  }
  rebuildOverlayFolder();
  frameAll();
  renderer.setAnimationLoop(frame);
  demo.ready = true;
}

function frameAll() {
  _box.makeEmpty();
  if (source.view) _box.expandByObject(source.view.root);
  for (const t of targets) _box.expandByObject(t.group);
  if (_box.isEmpty()) return;
  _box.getCenter(_center);
  // A little to the right of the centre: the panel covers the right side of the canvas.
  const width = _box.max.x - _box.min.x;
  const x = _center.x + 0.08 * width;
  controls.target.set(x, Math.max(0.7, 0.8 * _center.y), 0);
  camera.position.set(x, 1.25, Math.max(3.2, 0.85 * width + 1.6));
}

// Hooks for automation (tests/browser/demo.test.mjs) and the console.
Object.assign(demo, {
  params,
  pause() { params.playing = false; },
  play() { params.playing = true; },
  seek(t) { params.time = t; },
  setMode(mode) { params.mode = mode; applyVisibility(); },
  setOverlay(kind, visible, name) {
    for (const t of targets) if (!name || t.name === name) t.overlays.setVisible(kind, visible);
  },
  targetNames: () => targets.map((t) => t.name),
  sourceName: () => (source.character ? source.character.name : null),
  download: () => downloadRetargeted(),
});

init().catch((error) => {
  showError(error.message);
  console.error(error);
});
