// Files in and out of the page: shipped files by URL, dropped or opened files by bytes (each one
// handed to `onFile(file)`), and the download of a retargeted clip, written by the core from the
// files themselves as `egomap retarget` writes it.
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

/**
 * The .glb of `target` (a {name, bytes} file) playing `motion` ({name, bytes}) retargeted from
 * `source` ({name, bytes}) with `options` (RetargetOptions fields): the file path of the core, so
 * the download equals the CLI's output. Returns {name, bytes}.
 */
export function retargetedGlb(egomap, { source, motion, target, options }) {
  const owned = [];
  const keep = (x) => { owned.push(x); return x; };
  try {
    const sourceAsset = keep(egomap.loadAsset(source.bytes, '', source.name));
    const targetAsset = keep(egomap.loadAsset(target.bytes, '', target.name));
    const sourceCharacter = keep(egomap.buildCharacter(sourceAsset, { name: source.name }));
    const targetCharacter = keep(egomap.buildCharacter(targetAsset, { name: target.name }));
    const motionAsset = keep(egomap.loadAsset(motion.bytes, '', motion.name));
    const clip = keep(egomap.remapClip(motionAsset, 0, sourceCharacter));
    const retargeter = keep(egomap.createRetargeter(sourceCharacter, targetCharacter,
      { ...options, debug: false }));
    const result = keep(retargeter.retargetClip(clip));
    const bytes = egomap.writeGlb(targetAsset, [result]);
    const stem = (name) => name.replace(/^.*[\\/]/, '').replace(/\.[^.]+$/, '');
    return { name: `${stem(target.name)}_${stem(motion.name)}_${retargeter.mode}.glb`, bytes };
  } finally {
    for (const x of owned.reverse()) x.delete();
  }
}

/** Saves bytes under `name` through a temporary link. */
export function saveBytes(name, bytes, type = 'model/gltf-binary') {
  const url = URL.createObjectURL(new Blob([bytes], { type }));
  const link = Object.assign(document.createElement('a'), { href: url, download: name });
  link.click();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}
