// The page's file handling beside main.js (docs/wasm-web.md "Files"): the meshopt / Draco decoders
// egomap.js uses for compressed glTF, multi-file drops (a .gltf with its .bin and textures), and
// the download of a retargeted clip in every output format the CLI writes.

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

function save(name, bytes, type) {
  const url = URL.createObjectURL(new Blob([bytes], { type }));
  const link = Object.assign(document.createElement('a'), { href: url, download: name });
  link.click();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

const MIME = {
  glb: 'model/gltf-binary', vrm: 'model/gltf-binary', vrma: 'model/gltf-binary',
  gltf: 'model/gltf+json', bvh: 'text/plain',
};

/**
 * Writes the retargeted clip in `choice` (an exportFormats() entry) and downloads it; a .gltf
 * downloads its .bin (and images) too. Returns [{name, bytes}] of what was saved.
 */
export function downloadExport(egomap, asset, character, clip, choice, baseName) {
  const animationOnly = choice === 'glb (animation only)';
  const format = animationOnly ? 'glb' : choice;
  const name = `${baseName}${animationOnly ? '_animation' : ''}.${format}`;
  const out = egomap.exportClip(asset, character, clip, format, {
    animationOnly,
    bufferUri: `${baseName}.bin`,
  });
  const saved = [{ name, bytes: out.bytes }];
  for (const f of out.files) saved.push({ name: f.uri, bytes: f.bytes });
  for (const s of saved) save(s.name, s.bytes, MIME[s.name.replace(/^.*\./, '')] || 'application/octet-stream');
  return saved.map((s) => ({ name: s.name, bytes: s.bytes.length, data: s.bytes }));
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
