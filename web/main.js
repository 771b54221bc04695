// The egomap demo page: the performer plays a contact-rich motion and each target character is
// retargeted live in WebAssembly through the three.js adapter (egomap/three ThreeRetargeter), in
// two copies: the egocentric result (solid) and the baseline rotation copy (a see-through ghost).
// Markers colour each skin contact kept / floating / sinking, and two close-ups show the contact
// region of the selected character, egocentric beside baseline. See web/README.md. State for
// automation: window.egomapDemo.
//
// Modules: stage.js (renderer, camera, labels, insets), rigs.js (files -> three.js rigs ->
// egomap characters), contact-view.js (contact markers), overlays.js (debug overlays),
// method-gui.js (the Method folder from the core's option list), files.js (files in and out).
import * as THREE from 'three';
import GUI from 'lil-gui';
import { createEgomap } from 'egomap';
import { ThreeRetargeter } from 'egomap/three';
import { CharacterOverlays, OVERLAY_KINDS } from './overlays.js';
import { Stage } from './stage.js';
import { PageRig, baseName, disposeObject } from './rigs.js';
import { addMethodFolder } from './method-gui.js';
import { ContactMarkers, KEPT_SHARE, PlantMarkers } from './contact-view.js';
import { fetchBytes, groupDroppedFiles, loadDecoders, normalizeDrop, retargetedExport,
  saveBytes, setupFileInput } from './files.js';

const DEFAULT_TARGETS = ['child', 'alien', 'woman'];
const SPACING = 1.3;  // metres between characters
const MODES = ['both', 'egocentric', 'baseline'];
const GHOST_COLOR = 0x4da3ff;
const _focus = new THREE.Vector3();
const _closeUpOffset = new THREE.Vector3();

const demo = {
  ready: false,
  error: null,
  frames: 0,
  msPerFrame: 0,
  fps: 0,
  time: 0,
  motion: null,
  characters: [],
  overlays: Object.fromEntries(OVERLAY_KINDS.map((k) => [k, 0])),
  closeUp: { target: null, focus: null },
};
window.egomapDemo = demo;

// One object for the panel (the three.js examples' style); the Method folder edits `method`.
const params = {
  motion: '',
  target: 'all',
  playing: true,
  time: 0,
  speed: 1,
  mode: 'both',
  contacts: true,
  closeUp: true,
  dropAs: 'auto',
  downloadFormat: 'glb',
  download: () => downloadRetargeted(),
  openFile: () => fileInput.click(),
};

let egomap = null;
let stage = null;
let gui = null;
let method = null;  // every RetargetOptions field, from egomap.defaultOptions()
let motionController, targetController, timeController, overlayFolder;
let fileInput = null;
const clock = new THREE.Clock();
const motionFiles = new Map();  // motion name -> {url} or {bytes}

// The source side: a character and the current motion as a Clip on its egomap character.
const source = { file: null, clip: null, motion: null, label: null };
const targets = [];  // TargetView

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

function formatContact(value) {
  return value === null || value === undefined ? '—' : `${(100 * value).toFixed(2)}%`;
}

// ------------------------------------------------------------------------------------------
// Targets: the model posed by the egocentric retargeter, its ghost by the baseline one.

class TargetView {
  constructor(file) {
    this.name = file.name;
    this.file = file;
    this.group = new THREE.Group();
    this.group.name = file.name;
    this.group.rotation.y = file.facingTurn;
    this.ghost = file.ghost(GHOST_COLOR);
    this.group.add(file.root, this.ghost.root);
    this.overlays = new CharacterOverlays(egomap, file.height);
    this.group.add(this.overlays.group);
    this.markers = {
      egocentric: new ContactMarkers(file.rig, egomap.egocentricJointBones, file.height),
      baseline: new ContactMarkers(this.ghost.rig, egomap.egocentricJointBones, file.height),
    };
    this.group.add(this.markers.egocentric.group, this.markers.baseline.group);
    this.plants = new PlantMarkers(file.rig, file.height);
    this.group.add(this.plants.group);
    this.label = stage.label(this.group, 'target', 1.1 * file.height);
    this.retargeters = { egocentric: null, baseline: null };
    this.metrics = { egocentric: null, baseline: null };
    this.contact = { egocentric: null, baseline: null };
    this.ms = 0;
  }

  rebuildRetargeters() {
    this.deleteRetargeters();
    this.retargeters.egocentric = new ThreeRetargeter(egomap, source.file.rig, this.file.rig,
      { ...method, mode: 'egocentric', debug: true });
    this.retargeters.baseline = new ThreeRetargeter(egomap, source.file.rig, this.ghost.rig,
      { ...method, mode: 'baseline', debug: true });
    this.lastTime = null;  // of the last update(): a seek or loop resets the foot planting
  }

  deleteRetargeters() {
    for (const key of Object.keys(this.retargeters)) {
      if (this.retargeters[key]) this.retargeters[key].dispose();
      this.retargeters[key] = null;
    }
  }

  // Retargets the current source frame in both modes; the adapter poses both models (and the
  // source, from the clip).
  update(time) {
    const start = performance.now();
    // The foot planting remembers past frames: a seek, a loop or a pause starts it afresh
    // (updateFromClip takes the frame step from the sampled times).
    const step = this.lastTime === null ? 0 : time - this.lastTime;
    const restart = !(step > 0 && step < 0.25);
    this.lastTime = time;
    for (const mode of ['egocentric', 'baseline']) {
      const r = this.retargeters[mode];
      if (restart) r.retargeter.reset();
      // Without a motion the source stays in its rest pose.
      if (source.clip) r.updateFromClip(source.clip, time);
      else r.update(restart ? undefined : step);
    }
    this.plants.update(this.retargeters.egocentric.retargeter,
      method.footPlanting && params.mode !== 'baseline');
    this.ms = 0.5 * (performance.now() - start);  // per retargeted character
    for (const mode of ['egocentric', 'baseline']) {
      // The markers need the crude-surface gaps only; the skin is measured for the readout.
      const metrics = this.retargeters[mode].contactMetrics({ skin: false });
      this.metrics[mode] = metrics;
      this.contact[mode] = metrics.meanContactError;
      const shown = params.contacts && (params.mode === 'both' || params.mode === mode);
      this.markers[mode].update(metrics, shown);
    }
    const debugMode = params.mode === 'baseline' ? 'baseline' : 'egocentric';
    this.overlays.update(this.retargeters[debugMode].retargeter.debug());
  }

  updateLabel() {
    const c = this.markers.egocentric.counts;
    this.label.element.innerHTML = `<b>${this.name}</b> ${this.file.height.toFixed(2)} m<br>` +
      `<span class="ego">ego ${formatContact(this.contact.egocentric)}</span> · ` +
      `<span class="base">base ${formatContact(this.contact.baseline)}</span>` +
      (c.kept + c.floating + c.sinking ? `<br><span class="kept">${c.kept} kept</span> ` +
        `<span class="floating">${c.floating} floating</span> ` +
        `<span class="sinking">${c.sinking} sinking</span>` : '');
  }

  dispose() {
    this.deleteRetargeters();
    this.overlays.dispose();
    for (const m of Object.values(this.markers)) m.dispose();
    this.plants.dispose();
    this.label.object.removeFromParent();
    this.ghost.rig.dispose();
    this.file.rig.dispose();
    disposeObject(this.ghost.root);
    disposeObject(this.file.root);
    this.group.removeFromParent();
  }
}

async function addTarget(name, bytes, { select = false } = {}) {
  const file = await PageRig.load(egomap, name, bytes);
  let view;
  try {
    view = new TargetView(file);
    view.rebuildRetargeters();
  } catch (error) {
    if (view) view.dispose();
    else { file.rig.dispose(); disposeObject(file.root); }
    throw error;
  }
  const existing = targets.findIndex((t) => t.name === name);
  if (existing >= 0) targets.splice(existing, 1)[0].dispose();
  targets.push(view);
  stage.scene.add(view.group);
  layout();
  refreshTargetPicker(select ? name : params.target);
  return view;
}

function layout() {
  targets.forEach((t, i) => t.group.position.set(SPACING * (i + 1), 0, 0));
}

function visibleTargets() {
  return targets.filter((t) => params.target === 'all' || t.name === params.target);
}

// The character the close-ups look at: the selected one, else the first.
function closeUpTarget() {
  return visibleTargets()[0] || null;
}

// ------------------------------------------------------------------------------------------
// Source and motion

async function setSourceCharacter(name, bytes) {
  const file = await PageRig.load(egomap, name, bytes);
  disposeSource();
  source.file = file;
  file.root.rotation.y = file.facingTurn;
  stage.scene.add(file.root);
  source.label = stage.label(file.root, 'source', 1.1 * file.height);
  source.label.element.innerHTML = `<b>${name}</b> (source) ${file.height.toFixed(2)} m`;
  // Until a motion is put on it, the new source stands in its rest pose.
  for (const t of targets) t.rebuildRetargeters();
}

function disposeSource() {
  if (source.clip) source.clip.delete();
  if (source.label) source.label.object.removeFromParent();
  if (source.file) {
    source.file.rig.dispose();
    disposeObject(source.file.root);
  }
  source.clip = source.file = source.label = null;
}

// Puts a motion on the source: on the current source character when the joint names match (as
// `egomap retarget --motion` does), otherwise the motion file becomes the source character.
async function setMotion(name, bytes) {
  const motion = egomap.loadAsset(bytes, '', name);
  try {
    if (motion.clips.length === 0) throw new Error(`${name}: the file has no animation clip`);
    let clip = null;
    if (source.file) {
      try {
        clip = egomap.remapClip(motion, 0, source.file.rig.character);
      } catch {
        clip = null;
      }
    }
    if (!clip) {
      await setSourceCharacter(name, bytes);
      clip = egomap.remapClip(motion, 0, source.file.rig.character);
    }
    if (source.clip) source.clip.delete();
    source.clip = clip;
    source.motion = { name, bytes };
    demo.motion = name;
    params.time = 0;
    if (timeController) timeController.max(Math.max(clip.duration, 1e-3));
  } finally {
    motion.delete();
  }
}

// ------------------------------------------------------------------------------------------
// Files

async function handleFile(file, resources) {
  const bytes = await normalizeDrop(egomap, file, resources);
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
    if (source.motion) await setMotion(source.motion.name, source.motion.bytes);
  } else {
    await addTarget(name, bytes, { select: true });
  }
  demo.lastDrop = { name: file.name, kind, accepted: true };
}

async function handleFiles(files) {
  for (const { file, resources } of await groupDroppedFiles(files)) {
    try {
      clearError();
      await handleFile(file, resources);
    } catch (error) {
      demo.lastDrop = { name: file.name, accepted: false, message: error.message };
      showError(error.message);
    }
  }
  rebuildOverlayFolder();
}

function downloadRetargeted() {
  const view = visibleTargets()[0];
  if (!view || !source.motion) return;
  try {
    clearError();
    const mode = params.mode === 'baseline' ? 'baseline' : 'egocentric';
    const saved = retargetedExport(egomap, {
      source: { name: source.file.name, bytes: source.file.bytes },
      motion: source.motion,
      target: { name: view.name, bytes: view.file.bytes },
      options: { ...method, mode },
      choice: params.downloadFormat,
    });
    for (const f of saved) saveBytes(f.name, f.bytes);
    demo.lastDownload = { name: saved[0].name, bytes: saved[0].bytes.length, data: saved[0].bytes,
      files: saved.map((f) => f.name) };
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
      .name('target').onChange(onTargetPicked);
    targetController.updateDisplay();
  }
  onTargetPicked();
}

// Shows the picked character(s) and frames them.
function onTargetPicked() {
  applyVisibility();
  frameSelection();
}

// The camera on the picked character(s) (with the source when all are shown), from the front.
function frameSelection() {
  const shown = visibleTargets().map((t) => t.file);
  if (params.target === 'all') stage.frameCharacters(source.file ? [source.file, ...shown] : shown);
  else stage.frameCharacters(shown, 0.62);
}

function applyVisibility() {
  for (const t of targets) {
    t.group.visible = params.target === 'all' || t.name === params.target;
    t.label.object.visible = t.group.visible;  // CSS2DRenderer does not look at the parents
    t.file.root.visible = params.mode !== 'baseline';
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
  targetController = playback.add(params, 'target', ['all']).name('target')
    .onChange(onTargetPicked);
  playback.add(params, 'playing').name('play').listen();
  timeController = playback.add(params, 'time', 0, 1, 0.001).name('scrub').listen()
    .onChange(() => { demo.scrubbed = true; });
  playback.add(params, 'speed', 0, 2, 0.05);
  playback.add(params, 'mode', MODES).onChange(applyVisibility);
  const view = gui.addFolder('View');
  view.add(params, 'contacts').name('contact markers');
  view.add(params, 'closeUp').name('close-ups');
  // The core's options (docs/choices.md): our extensions of the paper's method and its constants.
  addMethodFolder(gui, egomap.optionInfos, method, () => {
    for (const t of targets) t.rebuildRetargeters();
  });
  const files = gui.addFolder('Files');
  files.add(params, 'dropAs', ['auto', 'target', 'source', 'motion']).name('drop as');
  files.add(params, 'openFile').name('open file…');
  files.add(params, 'downloadFormat', ['glb', 'gltf', 'vrm', 'vrma', 'bvh', 'glb (animation only)'])
    .name('download as');
  files.add(params, 'download').name('download retargeted');
  rebuildOverlayFolder();
}

// ------------------------------------------------------------------------------------------
// Frame loop

let fpsFrames = 0;
let fpsStart = 0;
let readoutAt = 0;

// The two close-ups of the contact region: the egocentric model alone, then the baseline ghost
// drawn solid in its place, from the same camera offset. Made once; `closeUpView` says whose.
let closeUpView = null;
const closeUps = ['egocentric', 'baseline'].map((mode) => ({
  focus: new THREE.Vector3(),
  offset: new THREE.Vector3(),
  before: () => showOnly(closeUpView, mode),
  after: () => restoreVisibility(closeUpView),
}));
const noCloseUps = [];
let captionsPlacedFor = null;
const insetCaptions = [document.getElementById('inset-ego'), document.getElementById('inset-base')];

function showOnly(view, mode) {
  for (const t of targets) t.group.visible = t === view;
  if (source.file) source.file.root.visible = false;
  view.file.root.visible = mode === 'egocentric';
  view.ghost.root.visible = mode === 'baseline';
  view.markers.egocentric.group.visible = mode === 'egocentric';
  view.markers.baseline.group.visible = mode === 'baseline';
  view.overlays.group.visible = false;
  for (const m of view.ghost.materials) {
    m.opacity = mode === 'baseline' ? 1 : 0.5;
    m.transparent = mode !== 'baseline';
    m.depthWrite = mode === 'baseline';
  }
}

function restoreVisibility(view) {
  showOnly(view, 'both');
  for (const m of view.ghost.materials) {
    m.opacity = 0.5;
    m.transparent = true;
    m.depthWrite = false;
  }
  view.markers.egocentric.group.visible = true;
  view.markers.baseline.group.visible = true;
  view.overlays.group.visible = true;
  if (source.file) source.file.root.visible = true;
  applyVisibility();
}

function prepareCloseUps() {
  const view = params.closeUp ? closeUpTarget() : null;
  demo.closeUp.target = view ? view.name : null;
  const rects = stage.insets();
  const placed = captionsPlacedFor === rects;
  captionsPlacedFor = rects;
  for (let i = 0; i < insetCaptions.length; i++) {
    const c = insetCaptions[i];
    if (!c || (placed && c.hidden === !view)) continue;
    c.hidden = !view;
    c.style.left = `${rects[i].x}px`;
    c.style.bottom = `${rects[i].y + rects[i].height - 20}px`;
  }
  closeUpView = view;
  if (!view) return noCloseUps;
  // The contact that changed most (the arms' first), on each model; else the chest.
  const joint = ContactMarkers.focusJoint(view.metrics.egocentric, view.metrics.baseline,
    egomap.egocentricJointCount);
  let focus = view.markers.egocentric.jointPosition(joint, _focus);
  if (!focus) {
    const chest = view.file.rig.boneObject('chest') || view.file.rig.boneObject('hips');
    if (!chest) return noCloseUps;
    focus = chest.getWorldPosition(_focus);
  }
  demo.closeUp.focus = focus.toArray(demo.closeUp.focus || []);
  demo.closeUp.joint = joint >= 0 ? egomap.egocentricJointBones[joint] : null;
  const h = view.file.height;
  _closeUpOffset.set(0.15 * h, 0.1 * h, 0.7 * h);
  for (let i = 0; i < closeUps.length; i++) {
    const c = closeUps[i];
    // Each close-up on its own model's joint, from the same offset.
    const own = i === 1 ? view.markers.baseline.jointPosition(joint, c.focus) : null;
    if (!own) c.focus.copy(focus);
    c.offset.copy(_closeUpOffset);
  }
  return closeUps;
}

function frame() {
  const dt = Math.min(clock.getDelta(), 0.1);
  if (source.clip && params.playing) {
    params.time += dt * params.speed;
    if (params.time > source.clip.duration) params.time = 0;
  }
  demo.time = params.time;
  if (source.file) {
    let total = 0;
    let count = 0;
    for (const t of visibleTargets()) {
      t.update(params.time);
      total += t.ms;
      count++;
    }
    demo.msPerFrame = count > 0 ? total / count : 0;
    updateDemoState();
    demo.frames++;
  }
  stage.controls.update();
  stage.render(prepareCloseUps());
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
  demo.plantedFeet = 0;
  let n = 0;  // entries of demo.characters are reused from frame to frame
  for (const t of shown) {
    demo.plantedFeet += t.plants.planted;
    for (const key of Object.keys(demo.overlays)) {
      demo.overlays[key] += t.overlays.visible[key] ? t.overlays.counts[key] : 0;
    }
    for (const mode of ['egocentric', 'baseline']) {
      if (params.mode !== 'both' && params.mode !== mode) continue;
      const entry = demo.characters[n] || (demo.characters[n] = { contacts: {} });
      n++;
      entry.name = t.name;
      entry.mode = mode;
      entry.msPerFrame = t.ms;
      entry.contactError = t.contact[mode];
      Object.assign(entry.contacts, t.markers[mode].counts);
    }
  }
  demo.characters.length = n;
}

// Contacts of the last frame kept on the skins (docs/evaluation.md "Contact on the skin").
function formatSkin(retargeter) {
  if (!retargeter) return '—';
  const s = retargeter.contactMetrics().skin;
  return s.measured > 0 ? `${s.kept}/${s.measured}` : '—';
}

function updateReadout() {
  if (!demo.ready) return;
  const lines = [
    `motion ${demo.motion || '—'}   t ${params.time.toFixed(2)} s   ${demo.fps.toFixed(0)} fps   ` +
      `${demo.msPerFrame.toFixed(3)} ms/frame/character (WASM)`,
    'character      ms/frame   contact error: egocentric   baseline   skin kept: ego   base',
  ];
  for (const t of visibleTargets()) {
    lines.push(`${t.name.padEnd(14)} ${t.ms.toFixed(3).padStart(8)}   ` +
      `${formatContact(t.contact.egocentric).padStart(26)}   ` +
      `${formatContact(t.contact.baseline).padStart(8)}   ` +
      `${formatSkin(t.retargeters.egocentric).padStart(14)}   ` +
      `${formatSkin(t.retargeters.baseline).padStart(5)}`);
    t.updateLabel();
  }
  lines.push('contact error (METHOD 8): |gap_target/h_target - gap_source/h_source| where a');
  lines.push(`source limb touches the body; markers: kept within ${100 * KEPT_SHARE} % of the ` +
    'height, floating, sinking; skin kept: source part pairs within 1 cm whose target skin');
  lines.push('gap is <= 1.5 % H, depth <= source + 1 cm');
  readout.textContent = lines.join('\n');
}

// ------------------------------------------------------------------------------------------
// Start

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
  stage = new Stage(document.getElementById('viewport'));
  egomap = await createEgomap();
  method = egomap.defaultOptions();
  // Compressed glTF (meshopt, Draco): decoded in JS before the core reads it (web/files.js).
  try {
    egomap.setDecoders(await loadDecoders());
  } catch (error) {
    console.warn(`compressed glTF will not load: ${error.message}`);
  }
  setupGui();
  fileInput = setupFileInput((files) => { demo.pendingDrop = handleFiles(files); });
  const manifest = await (await fetch('/manifest.json')).json();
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
  frameSelection();
  stage.renderer.setAnimationLoop(frame);
  demo.ready = true;
}

// Hooks for automation (tests/browser/demo.test.mjs) and the console.
Object.assign(demo, {
  params,
  method: () => ({ ...method }),
  optionNames: () => egomap.optionInfos.map((o) => o.name),
  pause() { params.playing = false; },
  play() { params.playing = true; },
  seek(t) { params.time = t; },
  setMode(mode) { params.mode = mode; applyVisibility(); },
  selectTarget(name) { refreshTargetPicker(name); },
  setOption(name, value) {
    method[name] = value;
    for (const t of targets) t.rebuildRetargeters();
  },
  setOverlay(kind, visible, name) {
    for (const t of targets) if (!name || t.name === name) t.overlays.setVisible(kind, visible);
  },
  targetNames: () => targets.map((t) => t.name),
  // Per egocentric joint of target `name`: bone, in contact, state of each result.
  contactJoints(name) {
    const t = targets.find((x) => x.name === name);
    if (!t || !t.metrics.egocentric) return null;
    return egomap.egocentricJointBones.map((bone, j) => ({ bone,
      inContact: !!t.metrics.egocentric.inContact[j],
      egocentric: t.markers.egocentric.states[j], baseline: t.markers.baseline.states[j],
      gapChange: [t.metrics.egocentric.gapChange[j], t.metrics.baseline.gapChange[j]] }));
  },
  sourceName: () => (source.file ? source.file.name : null),
  cameraTarget: () => stage.controls.target.toArray(),
  // Where character `name` is drawn: its feet's x and its feet / head height as fractions of the
  // canvas (0 left / bottom, 1 right / top).
  onScreen(name) {
    const t = targets.find((x) => x.name === name);
    if (!t) return null;
    const at = (y) => {
      const p = t.file.root.getWorldPosition(new THREE.Vector3());
      p.y = y;
      p.project(stage.camera);
      return { x: 0.5 * (p.x + 1), y: 0.5 * (p.y + 1) };
    };
    const feet = at(0);
    const head = at(t.file.height);
    return { x: feet.x, bottom: feet.y, top: head.y };
  },
  // Where character `name` (a target, or the source) faces as drawn: the world horizontal
  // direction of left-shoulder-to-right-shoulder turned to forward (left x up), {x, z}.
  facing(name) {
    const t = targets.find((x) => x.name === name);
    const rig = t ? t.file.rig : (source.file && source.file.name === name ? source.file.rig : null);
    if (!rig) return null;
    const joints = rig.character.resolvedJoints;
    const at = (bone) => rig.objects[joints[bone]].getWorldPosition(new THREE.Vector3());
    const left = at('leftUpperArm').sub(at('rightUpperArm'));
    const forward = left.cross(new THREE.Vector3(0, 1, 0)).setY(0).normalize();
    return { x: forward.x, z: forward.z };
  },
  download: (format) => {
    if (format) params.downloadFormat = format;
    downloadRetargeted();
  },
});

init().catch((error) => {
  showError(error.message);
  console.error(error);
});
