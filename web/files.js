// Files in and out of the page (docs/wasm-web.md "Files"): shipped files by URL, dropped or opened
// files by bytes (a .gltf grouped with the .bin and images it names; a .gltf or a compressed .glb
// turned into one plain .glb), the meshopt / Draco decoders egomap.js uses, and the download of a
// retargeted clip in every format `egomap retarget` writes, written by the core from the files.
export async function fetchBytes(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  return new Uint8Array(await response.arrayBuffer());
}

/** Drop anywhere on the page, or the returned input's file dialog; `onFiles(File[])`. */
export function setupFileInput(onFiles) {
  const input = Object.assign(document.createElement('input'), { type: 'file', multiple: true,
    accept: '.glb,.gltf,.vrm,.vrma,.bvh' });
  const body = document.body;
  body.addEventListener('dragover', (event) => {
    event.preventDefault();
    body.classList.add('dragging');
  });
  body.addEventListener('dragleave', () => body.classList.remove('dragging'));
  body.addEventListener('drop', (event) => {
    event.preventDefault();
    body.classList.remove('dragging');
    onFiles(Array.from(event.dataTransfer ? event.dataTransfer.files : []));
  });
  input.addEventListener('change', () => {
    onFiles(Array.from(input.files));
    input.value = '';
  });
  return input;
}

// The decoders three.js ships (the same meshoptimizer and Draco builds as npm's): loaded once.
let decodersPromise = null;
export function loadDecoders() {
  if (!decodersPromise) {
    decodersPromise = (async () => {
      const { MeshoptDecoder } = await import('/node_modules/three/examples/jsm/libs/meshopt_decoder.module.js');
      await MeshoptDecoder.ready;
      const dracoBase = '/node_modules/three/examples/jsm/libs/draco/';
      if (typeof globalThis.DracoDecoderModule !== 'function') {
        await new Promise((resolve, reject) => {
          const script = Object.assign(document.createElement('script'),
            { src: `${dracoBase}draco_decoder.js`, onload: resolve, onerror: () => reject(new Error('cannot load the Draco decoder')) });
          document.head.appendChild(script);
        });
      }
      const draco = await globalThis.DracoDecoderModule({ locateFile: (file) => dracoBase + file });
      return { meshopt: MeshoptDecoder, draco };
    })();
  }
  return decodersPromise;
}

const RESOURCE = /\.(bin|png|jpe?g|webp|ktx2)$/i;

/**
 * Groups dropped files: each model or motion file with the files a .gltf may name (.bin buffers
 * and images, by file name). Returns [{file, resources: Map<name, Uint8Array>}].
 */
export async function groupDroppedFiles(files) {
  const list = Array.from(files);
  const resources = new Map();
  for (const f of list) {
    if (RESOURCE.test(f.name)) resources.set(f.name, new Uint8Array(await f.arrayBuffer()));
  }
  return list.filter((f) => !RESOURCE.test(f.name)).map((file) => ({
    file,
    resources: /\.gltf$/i.test(file.name) ? resources : new Map(),
  }));
}

/** The download formats for a target: every one `egomap retarget --out` writes. */
export function exportFormats(asset) {
  const formats = ['glb', 'gltf'];
  if (asset.format === 'vrm') formats.push('vrm');
  formats.push('vrma', 'bvh', 'glb (animation only)');
  return formats;
}

const MIME = {
  glb: 'model/gltf-binary', vrm: 'model/gltf-binary', vrma: 'model/gltf-binary',
  gltf: 'model/gltf+json', bvh: 'text/plain',
};

/**
 * `target` (a {name, bytes} file) playing `motion` ({name, bytes}) retargeted from `source`
 * ({name, bytes}) with `options` (RetargetOptions fields), written in `choice` (an
 * exportFormats() entry) by Egomap.retargetFiles, the CLI's file path, so the download equals
 * the CLI's output.
 * Returns [{name, bytes}]: the file, then what a .gltf names beside it.
 */
export function retargetedExport(egomap, { source, motion, target, options, choice = 'glb' }) {
  const formats = (() => {
    const asset = egomap.loadAsset(target.bytes, '', target.name);
    try {
      return exportFormats(asset);
    } finally {
      asset.delete();
    }
  })();
  const animationOnly = choice === 'glb (animation only)';
  const format = animationOnly ? 'glb' : formats.includes(choice) ? choice : 'glb';
  const stem = (name) => name.replace(/^.*[\\/]/, '').replace(/\.[^.]+$/, '');
  const mode = options.mode === 'baseline' ? 'baseline' : 'egocentric';
  const base = `${stem(target.name)}_${stem(motion.name)}_${mode}`;
  const out = egomap.retargetFiles({ source, target, motion, format,
    options: { ...options, animationOnly, bufferUri: `${base}.bin` } });
  const files = [{ name: `${base}${animationOnly ? '_animation' : ''}.${format}`, bytes: out.bytes }];
  for (const f of out.files) files.push({ name: f.uri, bytes: f.bytes });
  return files;
}

/** Saves bytes under `name` through a temporary link (the type from the extension). */
export function saveBytes(name, bytes, type = MIME[name.replace(/^.*\./, '')] || 'application/octet-stream') {
  const url = URL.createObjectURL(new Blob([bytes], { type }));
  const link = Object.assign(document.createElement('a'), { href: url, download: name });
  link.click();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

/**
 * The bytes the page works with for a dropped file: a .gltf (with the dropped files it names) or
 * a compressed .glb becomes one plain .glb (egomap's export of its own document: buffers and
 * images packed in, meshopt / Draco decoded), which three.js and egomap both read as is.
 */
export async function normalizeDrop(egomap, file, resources) {
  const bytes = new Uint8Array(await file.arrayBuffer());
  const isGltf = /\.gltf$/i.test(file.name);
  const { usesCompression } = await import('egomap');
  if (!isGltf && !(usesCompression && usesCompression(bytes))) return bytes;
  const asset = egomap.loadAsset(bytes, '', file.name, { resources });
  try {
    return egomap.writeGlb(asset, [], { keepAnimations: true });
  } finally {
    asset.delete();
  }
}
