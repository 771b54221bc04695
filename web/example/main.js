// egomap example app: uses only the npm package's public API, as an app would. Loads the
// performer, a contact motion and a target with three's GLTFLoader, retargets every frame with
// egomap/three and draws both (when WebGL is available). Sets window.result for the tests.
// Assets are fetched from window.EGOMAP_ASSETS (default: the repository's assets/ folder).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { createEgomap, version } from 'egomap';
import { ThreeRetargeter } from 'egomap/three';

// (A variable, not a literal, so bundlers leave this URL alone.)
const repositoryAssets = '../../assets/';
const assets = window.EGOMAP_ASSETS || new URL(repositoryAssets, import.meta.url).href;
const params = new URLSearchParams(location.search);
const targetName = params.get('target') || 'child';
const motionName = params.get('motion') || 'clapping';

const loader = new GLTFLoader();
const load = (path) => loader.loadAsync(new URL(path, assets).href);

const status = document.getElementById('status');
const say = (text) => { if (status) status.textContent = text; };

async function main() {
  const [egomap, performer, motion, target] = await Promise.all([
    createEgomap(),
    load('characters/performer.glb'),
    load(`motions/${motionName}.glb`),
    load(`characters/${targetName}.glb`),
  ]);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xeeeeee);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 3));
  performer.scene.position.x = -0.6;
  target.scene.position.x = 0.6;
  scene.add(performer.scene, target.scene);

  // The source is animated by three.js; the retargeter copies its pose onto the target.
  const mixer = new THREE.AnimationMixer(performer.scene);
  mixer.clipAction(motion.animations[0]).play();
  const retargeter = new ThreeRetargeter(egomap, performer.scene, target.scene);

  let renderer = null;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true });
    renderer.setSize(innerWidth, innerHeight);
    document.body.appendChild(renderer.domElement);
  } catch (error) {
    say(`no WebGL (${error.message}); retargeting without drawing`);
  }
  const camera = new THREE.PerspectiveCamera(40, innerWidth / innerHeight, 0.1, 50);
  camera.position.set(0, 1.1, 4);

  const clock = new THREE.Clock();
  let frames = 0;
  function frame() {
    mixer.update(Math.min(clock.getDelta(), 0.1));
    retargeter.update();
    frames++;
    if (frames === 30 || !window.result) {
      const hand = retargeter.target.boneObject('leftHand');
      const handWorld = hand.getWorldPosition(new THREE.Vector3());
      const metrics = retargeter.contactMetrics();
      window.result = { version, simd: egomap.simd, frames, target: targetName, motion: motionName,
        height: retargeter.target.character.height, handWorld: handWorld.toArray(),
        contactCount: metrics.contactCount, meanContactError: metrics.meanContactError };
      say(`egomap ${version}: ${motionName} on ${targetName}`);
    }
    if (renderer) renderer.render(scene, camera);
    requestAnimationFrame(frame);
  }
  frame();
}

main().catch((error) => {
  window.result = { error: String(error && error.message || error) };
  say(`error: ${window.result.error}`);
  console.error(error);
});
