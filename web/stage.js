// The page's three.js stage: renderer, scene, orbit camera, name labels (CSS2DRenderer), a camera
// move that frames one object, and the close-up insets (the contact region of the selected
// character, egocentric beside baseline) drawn into corners of the same canvas.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { CSS2DObject, CSS2DRenderer } from 'three/addons/renderers/CSS2DRenderer.js';

const _box = new THREE.Box3();
const _size = new THREE.Vector3();
const _center = new THREE.Vector3();
const _offset = new THREE.Vector3();

export class Stage {
  constructor(container) {
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.setSize(window.innerWidth, window.innerHeight);
    this.renderer.autoClear = false;
    container.appendChild(this.renderer.domElement);
    this.labels = new CSS2DRenderer();
    this.labels.setSize(window.innerWidth, window.innerHeight);
    this.labels.domElement.className = 'labels';
    container.appendChild(this.labels.domElement);

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x1d2024);
    this.camera = new THREE.PerspectiveCamera(40, window.innerWidth / window.innerHeight, 0.05, 100);
    this.camera.position.set(2.6, 1.6, 6.2);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(2.6, 0.85, 0);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x445566, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(3, 6, 5);
    this.scene.add(sun);
    this.scene.add(new THREE.GridHelper(20, 40, 0x556070, 0x33383f));
    // The close-up camera (one for both insets: the baseline inset moves it by the same offset).
    this.closeUp = new THREE.PerspectiveCamera(35, 4 / 3, 0.01, 20);
    window.addEventListener('resize', () => this.resize());
  }

  resize() {
    this.camera.aspect = window.innerWidth / window.innerHeight;
    this.camera.updateProjectionMatrix();
    this.renderer.setSize(window.innerWidth, window.innerHeight);
    this.labels.setSize(window.innerWidth, window.innerHeight);
  }

  /** A name label that follows `parent`, `height` metres above its origin. */
  label(parent, className, height) {
    const element = document.createElement('div');
    element.className = `label ${className}`;
    const object = new CSS2DObject(element);
    object.position.set(0, height, 0);
    parent.add(object);
    return { object, element };
  }

  /**
   * Points the orbit camera at characters ({root, height}; the root's world x and z are where it
   * stands), from the front, all of them in view with room for the labels. screenX: where their
   * middle lands across the canvas (0 left, 1 right): the panel covers the right and the close-ups
   * the bottom left, so a row goes a little left of the middle and one character right of the
   * close-ups.
   */
  frameCharacters(characters, screenX = 0.4) {
    _box.makeEmpty();
    for (const c of characters) {
      if (!c) continue;
      c.root.updateWorldMatrix(true, false);
      c.root.getWorldPosition(_center);
      _box.expandByPoint(_size.set(_center.x - 0.4 * c.height, 0, _center.z - 0.2 * c.height));
      _box.expandByPoint(_size.set(_center.x + 0.4 * c.height, 1.25 * c.height,
        _center.z + 0.2 * c.height));
    }
    if (_box.isEmpty()) return;
    _box.getSize(_size);
    _box.getCenter(_center);
    const tan = Math.tan(THREE.MathUtils.degToRad(this.camera.fov) / 2);
    // The panel covers about a fifth of the canvas on the right: fit into the rest.
    const aspect = 0.8 * this.camera.aspect;
    const distance = Math.max((0.75 * _size.y) / tan, (0.55 * _size.x) / (tan * aspect)) +
      0.5 * _size.z;
    const x = _center.x - (2 * screenX - 1) * distance * tan * this.camera.aspect;
    // Aimed low so the feet stay above the close-ups in the bottom corner.
    this.controls.target.set(x, 0.3 * _size.y, _center.z);
    this.camera.position.set(x, 0.55 * _size.y, _center.z + distance);
    this.controls.update();
  }

  /** Inset rectangles (CSS pixels, from the bottom left) of the two close-ups (kept, not made
   * per frame). */
  insets() {
    const width = Math.round(Math.min(300, 0.23 * window.innerWidth));
    if (this._insets && this._insets.width === width) return this._insets.rects;
    const height = Math.round(0.75 * width);
    const margin = 12;
    this._insets = { width, rects: [
      { x: margin, y: margin, width, height },
      { x: 2 * margin + width, y: margin, width, height },
    ] };
    return this._insets.rects;
  }

  /**
   * Draws the main view, then each close-up: `views` = [{focus (Vector3, world), offset (Vector3,
   * camera from focus), before(), after()}]; before/after switch what the inset shows.
   */
  render(views) {
    const r = this.renderer;
    const w = window.innerWidth;
    const h = window.innerHeight;
    r.setScissorTest(false);
    r.setViewport(0, 0, w, h);
    r.clear();
    r.render(this.scene, this.camera);
    const rects = this.insets();
    views.forEach((view, i) => {
      if (!view || i >= rects.length) return;
      const rect = rects[i];
      this.closeUp.aspect = rect.width / rect.height;
      this.closeUp.updateProjectionMatrix();
      this.closeUp.position.copy(view.focus).add(_offset.copy(view.offset));
      this.closeUp.lookAt(view.focus);
      r.setScissorTest(true);
      r.setScissor(rect.x, rect.y, rect.width, rect.height);
      r.setViewport(rect.x, rect.y, rect.width, rect.height);
      r.setClearColor(0x111317, 1);
      r.clear();
      view.before();
      const background = this.scene.background;
      this.scene.background = null;
      r.render(this.scene, this.closeUp);
      this.scene.background = background;
      view.after();
    });
    r.setScissorTest(false);
    r.setViewport(0, 0, w, h);
    this.labels.render(this.scene, this.camera);
  }
}
