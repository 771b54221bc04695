// The demo page in Debian's headless Chromium (SwiftShader WebGL), driven by playwright-core:
// loads without console errors, becomes ready, animates, every overlay toggle changes what is
// drawn (counts and pixels), the page is built on the three.js adapter (labels, a ghost that shows,
// skin contacts coloured, close-ups, a camera that frames the picked character, the Method folder
// from the core's option list), dropped files are accepted or rejected with their message, and
// screenshots are saved as artifacts/demo.png and artifacts/demo_child.png; a character facing -Z
// is drawn facing the camera.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, readdirSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { openBrowserSession } from '../../tools/browser_session.mjs';

const repoRoot = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
const sharedData = resolve(process.env.EGOMAP_SHARED_DIR || join(repoRoot, '..', 'shared'), 'data');
const artifacts = join(repoRoot, 'artifacts');
const OVERLAYS = ['referencePoints', 'lines', 'planes', 'capsules', 'trunk', 'targets'];

let session;
let baseUrl;
let context;
let page;
const consoleErrors = [];

function firstFile(candidates) {
  return candidates.find((p) => p && existsSync(p)) || null;
}
function listFolder(folder, extension) {
  if (!existsSync(folder)) return [];
  return readdirSync(folder).filter((n) => n.endsWith(extension)).sort().map((n) => join(folder, n));
}

before(async () => {
  session = await openBrowserSession({
    profilePrefix: 'egomap-chromium-',
    viewport: { width: 1280, height: 720 },
    chromiumArgs: ['--disable-background-networking', '--disable-component-update',
      '--disable-sync', '--enable-unsafe-swiftshader', '--use-angle=swiftshader'],
  });
  ({ baseUrl, context } = session);
  page = context.pages()[0] || await context.newPage();
  page.on('console', (message) => {
    if (message.type() === 'error') consoleErrors.push(message.text());
  });
  page.on('pageerror', (error) => consoleErrors.push(`pageerror: ${error.message}`));
});

after(async () => {
  if (session) await session.close();
});

const demo = (fn, arg) => page.evaluate(fn, arg);
async function waitFrames(count) {
  const start = await demo(() => window.egomapDemo.frames);
  await page.waitForFunction((n) => window.egomapDemo.frames >= n, start + count,
    { timeout: 60000 });
}
async function screenshot() {
  return page.screenshot({ type: 'png' });
}

async function drop(path, name) {
  const b64 = readFileSync(path).toString('base64');
  return page.evaluate(async ({ fileName, data }) => {
    const binary = atob(data);
    const bytes = new Uint8Array(binary.length);
    for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
    const transfer = new DataTransfer();
    transfer.items.add(new File([bytes], fileName));
    document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, bubbles: true,
      cancelable: true }));
    await window.egomapDemo.pendingDrop;
    return { lastDrop: window.egomapDemo.lastDrop, error: window.egomapDemo.error };
  }, { fileName: name, data: b64 });
}

test('the page loads, becomes ready without console errors, and animates', async () => {
  await page.goto(baseUrl);
  await page.waitForFunction(() => window.egomapDemo && (window.egomapDemo.ready ||
    window.egomapDemo.error), null, { timeout: 180000 });
  const state = await demo(() => ({ ready: window.egomapDemo.ready, error: window.egomapDemo.error,
    characters: window.egomapDemo.characters, targets: window.egomapDemo.targetNames() }));
  assert.equal(state.error, null);
  assert.equal(state.ready, true);
  assert.ok(state.targets.length >= 1, 'no target characters');
  const t0 = await demo(() => window.egomapDemo.time);
  await waitFrames(10);
  const s = await demo(() => ({ frames: window.egomapDemo.frames, time: window.egomapDemo.time,
    ms: window.egomapDemo.msPerFrame, characters: window.egomapDemo.characters }));
  assert.ok(s.frames >= 10);
  // The default scene plays the first shipped motion: time must advance.
  const motion = await demo(() => window.egomapDemo.motion);
  assert.notEqual(motion, null, 'no default motion');
  assert.notEqual(s.time, t0, 'time does not advance');
  assert.ok(s.ms > 0, 'no time spent in wasm');
  // Both modes of every target are drawn by default.
  assert.ok(s.characters.some((c) => c.mode === 'egocentric'));
  assert.ok(s.characters.some((c) => c.mode === 'baseline'));
  assert.deepEqual(consoleErrors, []);
});

test('every overlay toggle changes the counts and the pixels', async () => {
  await demo(() => { window.egomapDemo.pause(); window.egomapDemo.seek(0.4); });
  for (const kind of OVERLAYS) await demo((k) => window.egomapDemo.setOverlay(k, false), kind);
  await waitFrames(3);
  const off = await screenshot();
  const counts = await demo(() => ({ ...window.egomapDemo.overlays }));
  for (const kind of OVERLAYS) assert.equal(counts[kind], 0, `${kind} drawn while off`);
  for (const kind of OVERLAYS) {
    await demo((k) => window.egomapDemo.setOverlay(k, true), kind);
    await waitFrames(3);
    const on = await screenshot();
    const c = await demo(() => ({ ...window.egomapDemo.overlays }));
    assert.ok(c[kind] > 0, `${kind}: nothing drawn when on`);
    assert.ok(!on.equals(off), `${kind}: the picture did not change`);
    await demo((k) => window.egomapDemo.setOverlay(k, false), kind);
    await waitFrames(3);
    const back = await demo(() => ({ ...window.egomapDemo.overlays }));
    assert.equal(back[kind], 0, `${kind}: still counted after turning it off`);
  }
  // The default look for the screenshot: overlays on the first target, playing.
  const first = await demo(() => window.egomapDemo.targetNames()[0]);
  for (const kind of ['referencePoints', 'lines', 'planes', 'capsules', 'targets']) {
    await demo(([k, n]) => window.egomapDemo.setOverlay(k, true, n), [kind, first]);
  }
  await demo(() => window.egomapDemo.play());
  await waitFrames(5);
  mkdirSync(artifacts, { recursive: true });
  await page.screenshot({ path: join(artifacts, 'demo.png') });
  assert.deepEqual(consoleErrors, []);
});

// Pixels of the main view (above the close-ups in the bottom corner; preserveDrawingBuffer) with
// the ghost's blue: b well above r and g.
function ghostPixels() {
  return page.evaluate(() => {
    const canvas = document.querySelector('#viewport canvas');
    const copy = Object.assign(document.createElement('canvas'), { width: canvas.width,
      height: canvas.height });
    const context2d = copy.getContext('2d');
    context2d.drawImage(canvas, 0, 0);
    const { data } = context2d.getImageData(0, 0, copy.width, Math.floor(0.6 * copy.height));
    let count = 0;
    for (let i = 0; i < data.length; i += 4) {
      if (data[i + 2] > data[i] + 80 && data[i + 2] > data[i + 1] + 25) count++;
    }
    return count;
  });
}

test('the page on ThreeRetargeter: labels, a visible ghost, coloured contacts, close-ups, framing',
  async () => {
    await demo(() => { window.egomapDemo.pause(); window.egomapDemo.seek(2.5); });
    for (const kind of OVERLAYS) await demo((k) => window.egomapDemo.setOverlay(k, false), kind);
    await waitFrames(3);
    // A name label per character (the source and every target).
    const names = await demo(() => window.egomapDemo.targetNames());
    const labels = await page.$$eval('.label', (els) => els.map((e) => e.textContent));
    for (const name of names) assert.ok(labels.some((l) => l.includes(name)), `no label ${name}`);
    assert.ok(labels.some((l) => l.includes('(source)')), labels.join(' | '));
    // The ghost shows where the baseline leaves the egocentric pose, and is gone without it.
    const both = await ghostPixels();
    await demo(() => window.egomapDemo.setMode('egocentric'));
    await waitFrames(3);
    const egoOnly = await ghostPixels();
    await demo(() => window.egomapDemo.setMode('both'));
    await waitFrames(3);
    assert.ok(both > 400 && both > 5 * egoOnly, `ghost pixels: ${both} with, ${egoOnly} without`);
    // Contacts coloured from the metrics; each state is one of the three.
    const state = await demo(() => window.egomapDemo.characters);
    for (const c of state) {
      const total = c.contacts.kept + c.contacts.floating + c.contacts.sinking;
      assert.ok(total > 0, `${c.name} ${c.mode}: no contact marked`);
    }
    // The close-ups look at the first shown character's contact region.
    const close = await demo(() => window.egomapDemo.closeUp);
    assert.equal(close.target, names[0]);
    assert.equal(close.focus.length, 3);
    assert.ok(await page.isVisible('#inset-ego') && await page.isVisible('#inset-base'));
    // Picking a character frames it: drawn large, right of the close-ups, left of the panel.
    const child = names.includes('child') ? 'child' : names[names.length - 1];
    const small = await demo((n) => window.egomapDemo.onScreen(n), child);
    await demo((n) => window.egomapDemo.selectTarget(n), child);
    await waitFrames(3);
    const framed = await demo((n) => window.egomapDemo.onScreen(n), child);
    assert.ok(framed.top - framed.bottom > 0.4, `${child} spans ${framed.top - framed.bottom}`);
    assert.ok(framed.top - framed.bottom > 1.3 * (small.top - small.bottom));
    assert.ok(framed.x > 0.5 && framed.x < 0.8, `${child} drawn at x ${framed.x}`);
    assert.ok(framed.top < 1 && framed.bottom > 0, JSON.stringify(framed));
    const closeChild = await demo(() => window.egomapDemo.closeUp);
    assert.equal(closeChild.target, child);
    const joints = await demo((n) => window.egomapDemo.contactJoints(n), child);
    assert.equal(joints.length, 8);
    // hand_over_mouth (the default motion) at 2.5 s: the hand is on the mouth. The egocentric
    // result keeps that contact within 1 % of the height, the baseline copy does not
    // (README "Contact quality").
    const motion = await demo(() => window.egomapDemo.motion);
    if (/mouth/.test(motion)) {
      const hand = joints.find((j) => j.bone === 'rightHand');
      assert.equal(hand.inContact, true);
      assert.equal(hand.egocentric, 'kept');
      assert.notEqual(hand.baseline, 'kept');
      assert.equal(closeChild.joint, 'rightHand');
    }
    mkdirSync(artifacts, { recursive: true });
    await page.screenshot({ path: join(artifacts, 'demo_child.png') });
    // The close-ups off: the corner changes.
    const withInsets = await screenshot();
    await demo(() => { window.egomapDemo.params.closeUp = false; });
    await waitFrames(3);
    assert.ok(!(await screenshot()).equals(withInsets));
    assert.ok(!(await page.isVisible('#inset-ego')));
    await demo(() => { window.egomapDemo.params.closeUp = true; });
    await demo(() => window.egomapDemo.selectTarget('all'));
    await demo(() => window.egomapDemo.play());
    await waitFrames(3);
    assert.deepEqual(consoleErrors, []);
  });

test('the Method folder is the core option list and its edits reach the retargeters', async () => {
  const infos = await demo(() => window.egomapDemo.optionNames());
  const shown = await page.$$eval('.lil-gui .lil-gui', (folders) => {
    const method = folders.find((f) => f.querySelector(':scope > .title')?.textContent === 'Method');
    return method ? Array.from(method.querySelectorAll('.controller .name'),
      (n) => n.textContent) : null;
  });
  assert.ok(shown, 'no Method folder');
  assert.deepEqual(shown, infos.filter((n) => n !== 'mode' && n !== 'debug'));
  const before = await demo(() => window.egomapDemo.characters.map((c) => c.contactError));
  await demo(() => { window.egomapDemo.pause(); window.egomapDemo.seek(2.5); });
  await waitFrames(2);
  const reference = await demo(() => window.egomapDemo.characters.map((c) => c.contactError));
  await demo(() => window.egomapDemo.setOption('passes', 1));
  await waitFrames(3);
  assert.equal((await demo(() => window.egomapDemo.method())).passes, 1);
  const changed = await demo(() => window.egomapDemo.characters.map((c) => c.contactError));
  assert.notDeepEqual(changed, reference, 'one pass gave the same contact errors as two');
  await demo(() => window.egomapDemo.setOption('passes', 2));
  await waitFrames(3);
  assert.deepEqual(await demo(() => window.egomapDemo.characters.map((c) => c.contactError)),
    reference);
  assert.ok(before.length > 0);
  // The planted-foot rings: shown under the standing performer's feet while the planting holds
  // them, gone with the planting off.
  await demo(() => window.egomapDemo.play());
  await waitFrames(10);
  assert.ok(await demo(() => window.egomapDemo.plantedFeet) > 0, 'no planted-foot ring');
  await demo(() => window.egomapDemo.setOption('footPlanting', false));
  await waitFrames(3);
  assert.equal(await demo(() => window.egomapDemo.plantedFeet), 0);
  await demo(() => window.egomapDemo.setOption('footPlanting', true));
  assert.deepEqual(consoleErrors, []);
});

test('dropped files: a character and a motion are accepted, a non-humanoid is rejected',
  async () => {
    const glb = firstFile([join(repoRoot, 'assets', 'characters', 'woman.glb'),
      ...listFolder(join(repoRoot, 'assets', 'characters'), '.glb'),
      join(sharedData, 'characters', 'stamenov_girl.glb')]);
    const bvh = firstFile([...listFolder(join(repoRoot, 'assets', 'motions'), '.bvh'),
      join(sharedData, 'motions', 'cmu_05_03_folding_arms_iclone-ccrig.bvh')]);
    assert.ok(glb, 'no glb character to drop');
    const r1 = await drop(glb, 'dropped_character.glb');
    assert.equal(r1.error, null);
    assert.equal(r1.lastDrop.accepted, true);
    assert.ok((await demo(() => window.egomapDemo.targetNames())).includes('dropped_character'));
    await waitFrames(3);
    if (bvh) {
      const r2 = await drop(bvh, 'dropped_motion.bvh');
      assert.equal(r2.error, null, r2.error);
      assert.equal(r2.lastDrop.kind, 'motion');
      assert.equal(await demo(() => window.egomapDemo.motion), 'dropped_motion.bvh');
      await waitFrames(3);
    }
    // The download button: the selected target with the current motion, written by wasm.
    const download = await demo(() => {
      window.egomapDemo.download();
      return { error: window.egomapDemo.error, last: window.egomapDemo.lastDownload };
    });
    assert.equal(download.error, null);
    assert.ok(download.last && download.last.bytes > 1000, JSON.stringify(download));
    assert.match(download.last.name, /\.glb$/);
    // A three-joint chain: a valid glTF that is not a humanoid.
    const chain = join(mkdtempSync(join(tmpdir(), 'egomap-chain-')), 'chain.gltf');
    const { writeFileSync } = await import('node:fs');
    writeFileSync(chain, JSON.stringify({ asset: { version: '2.0' }, scene: 0,
      scenes: [{ nodes: [0] }], nodes: [{ name: 'root', children: [1] },
        { name: 'middle', children: [2], translation: [0, 0.5, 0] },
        { name: 'tip', translation: [0, 0.5, 0] }] }));
    const r3 = await drop(chain, 'chain.gltf');
    assert.equal(r3.lastDrop.accepted, false);
    assert.match(r3.error, /not a humanoid: missing [a-zA-Z]+/);
    const shown = await page.textContent('#error');
    assert.match(shown, /not a humanoid: missing/);
    assert.ok(await page.isVisible('#error'));
    await waitFrames(3);
    assert.deepEqual(consoleErrors, []);
  });

// A GLB of `path` with every root node of its scene turned 180 degrees about +Y: the same body
// facing -Z, as VRM 0.x characters do.
function turnedGlb(path) {
  const glb = readFileSync(path);
  const jsonLength = glb.readUInt32LE(12);
  const doc = JSON.parse(glb.subarray(20, 20 + jsonLength).toString('utf8'));
  for (const n of doc.scenes[doc.scene || 0].nodes) {
    const node = doc.nodes[n];
    assert.ok(!node.matrix, 'a root node with a matrix');
    // (0, 1, 0, 0) * q, quaternions as glTF's (x, y, z, w); the translation turned with it.
    const [x, y, z, w] = node.rotation || [0, 0, 0, 1];
    node.rotation = [z, w, -x, -y];
    if (node.translation) node.translation = [-node.translation[0], node.translation[1],
      -node.translation[2]];
  }
  let text = JSON.stringify(doc);
  while (text.length % 4) text += ' ';
  const json = Buffer.from(text, 'utf8');
  const rest = glb.subarray(20 + jsonLength);
  const header = Buffer.alloc(20);
  header.writeUInt32LE(0x46546c67, 0);
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(20 + json.length + rest.length, 8);
  header.writeUInt32LE(json.length, 12);
  header.writeUInt32LE(0x4e4f534a, 16);
  return Buffer.concat([header, json, rest]);
}

// A character that faces -Z is turned to face the camera (+Z), and its contacts still show.
test('a character facing -Z is drawn facing the camera', async () => {
  const child = join(repoRoot, 'assets', 'characters', 'child.glb');
  if (!existsSync(child)) return;
  const path = join(mkdtempSync(join(tmpdir(), 'egomap-turned-')), 'turned_child.glb');
  const { writeFileSync } = await import('node:fs');
  writeFileSync(path, turnedGlb(child));
  const dropped = await drop(path, 'turned_child.glb');
  assert.equal(dropped.error, null, dropped.error);
  await waitFrames(3);
  for (const name of ['turned_child', 'child']) {
    const facing = await demo((n) => window.egomapDemo.facing(n), name);
    if (facing === null && name === 'child') continue;  // not among the page's targets
    assert.ok(facing, name);
    assert.ok(facing.z > 0.999 && Math.abs(facing.x) < 0.03, `${name}: ${JSON.stringify(facing)}`);
  }
  const source = await demo(() => window.egomapDemo.sourceName());
  const sourceFacing = await demo((n) => window.egomapDemo.facing(n), source);
  assert.ok(sourceFacing && sourceFacing.z > 0.999, JSON.stringify(sourceFacing));
  assert.deepEqual(consoleErrors, []);
});

// The downloads in every format (web/files.js): the VRM loads with @pixiv/three-vrm and plays
// its clip, the VRMA loads with @pixiv/three-vrm-animation and plays on that VRM, the glb of a
// textured character renders with its texture (coloured pixels), and a .gltf with its .bin
// dropped together is accepted.
test('downloads: VRM and VRMA play in three-vrm, the glb keeps its textures, multi-file .gltf drop',
  { skip: !existsSync(join(sharedData, 'characters', 'vrmc_isBinary_Overrides.vrm')) }, async () => {
    const vrmFile = join(sharedData, 'characters', 'vrmc_isBinary_Overrides.vrm');
    const dropped = await drop(vrmFile, 'dropped_vrm.vrm');
    assert.equal(dropped.error, null, dropped.error);
    const formats = {};
    for (const format of ['vrm', 'vrma', 'bvh', 'gltf', 'glb (animation only)']) {
      formats[format] = await demo((f) => {
        window.egomapDemo.selectTarget('dropped_vrm');
        window.egomapDemo.download(f);
        const d = window.egomapDemo.lastDownload;
        return { error: window.egomapDemo.error, name: d && d.name, bytes: d && d.bytes, files: d && d.files };
      }, format);
      assert.equal(formats[format].error, null, `${format}: ${formats[format].error}`);
      assert.ok(formats[format].bytes > 100, `${format}: ${JSON.stringify(formats[format])}`);
    }
    assert.match(formats.vrm.name, /\.vrm$/);
    assert.match(formats.vrma.name, /\.vrma$/);
    assert.deepEqual(formats.gltf.files.length, 2, 'the .gltf and its .bin');
    const played = await page.evaluate(async () => {
      const THREE = await import('three');
      const { GLTFLoader } = await import('three/addons/loaders/GLTFLoader.js');
      const { VRMLoaderPlugin } = await import('/node_modules/@pixiv/three-vrm/lib/three-vrm.module.js');
      const { VRMAnimationLoaderPlugin, createVRMAnimationClip } =
        await import('/node_modules/@pixiv/three-vrm-animation/lib/three-vrm-animation.module.js');
      const demoApi = window.egomapDemo;
      const parse = (bytes, plugin) => {
        const loader = new GLTFLoader();
        loader.register((parser) => plugin(parser));
        const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
        return new Promise((resolve, reject) => loader.parse(buffer, '', resolve, reject));
      };
      demoApi.download('vrm');
      const vrmGltf = await parse(demoApi.lastDownload.data, (p) => new VRMLoaderPlugin(p));
      const vrm = vrmGltf.userData.vrm;
      const result = { vrm: !!vrm, vrmClips: vrmGltf.animations.length };
      // The VRM's own (retargeted) clip plays: the raw upper arm turns.
      const arm = vrm.humanoid.getRawBoneNode('rightUpperArm');
      const rest = arm.quaternion.clone();
      const mixer = new THREE.AnimationMixer(vrmGltf.scene);
      mixer.clipAction(vrmGltf.animations[0]).play();
      mixer.update(vrmGltf.animations[0].duration * 0.6);
      result.vrmArmTurn = 2 * Math.acos(Math.min(1, Math.abs(rest.dot(arm.quaternion))));
      mixer.stopAllAction();
      vrm.humanoid.resetNormalizedPose();
      vrm.update(0);
      // The VRMA on the same VRM, through three-vrm-animation.
      demoApi.download('vrma');
      const vrmaGltf = await parse(demoApi.lastDownload.data, (p) => new VRMAnimationLoaderPlugin(p));
      const animation = vrmaGltf.userData.vrmAnimations && vrmaGltf.userData.vrmAnimations[0];
      result.vrma = !!animation;
      const clip = createVRMAnimationClip(animation, vrm);
      result.vrmaTracks = clip.tracks.length;
      const normalized = vrm.humanoid.getNormalizedBoneNode('rightUpperArm');
      const mixer2 = new THREE.AnimationMixer(vrm.scene);
      mixer2.clipAction(clip).play();
      mixer2.update(clip.duration * 0.6);
      vrm.update(0);
      result.vrmaArmTurn = 2 * Math.acos(Math.min(1, Math.abs(normalized.quaternion.w)));
      // Both paths put the raw arm the same way in world space (the VRMA relative to the rest).
      return result;
    });
    assert.ok(played.vrm && played.vrma, JSON.stringify(played));
    assert.equal(played.vrmClips, 1);
    assert.ok(played.vrmArmTurn > 0.1, `the VRM clip does not move the arm: ${played.vrmArmTurn}`);
    assert.ok(played.vrmaTracks >= 10, JSON.stringify(played));
    assert.ok(played.vrmaArmTurn > 0.1, `the VRMA does not move the arm: ${played.vrmaArmTurn}`);

    // A textured glb: the download renders with its texture.
    const textured = join(sharedData, 'characters', 'khronos_CesiumMan.glb');
    const d2 = await drop(textured, 'dropped_textured.glb');
    assert.equal(d2.error, null, d2.error);
    const coloured = await page.evaluate(async () => {
      const THREE = await import('three');
      const { GLTFLoader } = await import('three/addons/loaders/GLTFLoader.js');
      const demoApi = window.egomapDemo;
      demoApi.selectTarget('dropped_textured');
      demoApi.download('glb');
      const bytes = demoApi.lastDownload.data;
      const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
      const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(buffer, '', resolve, reject));
      const renderer = new THREE.WebGLRenderer({ preserveDrawingBuffer: true });
      renderer.setSize(128, 128);
      const scene = new THREE.Scene();
      scene.background = new THREE.Color(1, 1, 1);
      scene.add(new THREE.AmbientLight(0xffffff, 3));
      scene.add(gltf.scene);
      const box = new THREE.Box3().setFromObject(gltf.scene);
      const center = box.getCenter(new THREE.Vector3());
      const size = box.getSize(new THREE.Vector3()).length();
      const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100);
      camera.position.set(center.x, center.y, center.z + size * 1.2);
      camera.lookAt(center);
      renderer.render(scene, camera);
      const gl = renderer.getContext();
      const pixels = new Uint8Array(128 * 128 * 4);
      gl.readPixels(0, 0, 128, 128, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
      let saturated = 0;
      let textures = 0;
      gltf.scene.traverse((o) => { if (o.material && o.material.map) textures += 1; });
      for (let i = 0; i < pixels.length; i += 4) {
        const max = Math.max(pixels[i], pixels[i + 1], pixels[i + 2]);
        const min = Math.min(pixels[i], pixels[i + 1], pixels[i + 2]);
        if (max - min > 60) saturated += 1;
      }
      renderer.dispose();
      return { saturated, textures };
    });
    assert.ok(coloured.textures > 0, 'no textured material in the downloaded glb');
    assert.ok(coloured.saturated > 50, `too few coloured pixels: ${JSON.stringify(coloured)}`);

    // A .gltf with its .bin dropped together (written by the native CLI from CesiumMan, whose
    // texture is then beside it too).
    const cli = join(repoRoot, 'build', 'native', 'bin', 'egomap');
    if (existsSync(cli)) {
      const dir = mkdtempSync(join(tmpdir(), 'egomap-gltf-'));
      const { spawnSync } = await import('node:child_process');
      const r = spawnSync(cli, ['retarget', '--source', join(repoRoot, 'assets/motions/hand_over_mouth.glb'),
        '--target', textured, '--out', join(dir, 'man.gltf')], { encoding: 'utf8' });
      assert.equal(r.status, 0, r.stderr);
      const files = readdirSync(dir).map((n) => ({ name: n, data: readFileSync(join(dir, n)).toString('base64') }));
      assert.ok(files.length >= 2, JSON.stringify(files.map((f) => f.name)));
      const many = await page.evaluate(async (list) => {
        const transfer = new DataTransfer();
        for (const { name, data } of list) {
          const binary = atob(data);
          const bytes = new Uint8Array(binary.length);
          for (let i = 0; i < binary.length; i++) bytes[i] = binary.charCodeAt(i);
          transfer.items.add(new File([bytes], name));
        }
        document.body.dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, bubbles: true, cancelable: true }));
        await window.egomapDemo.pendingDrop;
        return { lastDrop: window.egomapDemo.lastDrop, error: window.egomapDemo.error,
          targets: window.egomapDemo.targetNames() };
      }, files);
      assert.equal(many.error, null, many.error);
      assert.equal(many.lastDrop.name, 'man.gltf');
      assert.ok(many.targets.includes('man'), JSON.stringify(many.targets));
    }
    await waitFrames(3);
    assert.deepEqual(consoleErrors, []);
  });
