// Decodes EXT_meshopt_compression and KHR_draco_mesh_compression in a .glb before its bytes reach
// the WebAssembly core (docs/io-gltf.md "Compressed files in JavaScript"). The decoders are the
// well-kept ones from npm, passed in by the caller as three.js's GLTFLoader takes them:
//   meshopt: MeshoptDecoder from 'meshoptimizer' (after `await MeshoptDecoder.ready`)
//   draco:   the module of `await (await import('draco3d')).createDecoderModule({})`
// The result is a .glb with the decoded data in its BIN chunk and both extensions removed from
// the bufferViews, primitives and extension lists together (the compression is removed
// consistently); everything else of the document is kept as it was.

const MESHOPT = 'EXT_meshopt_compression';
const DRACO = 'KHR_draco_mesh_compression';

function u32(bytes, at) {
  return new DataView(bytes.buffer, bytes.byteOffset + at, 4).getUint32(0, true);
}

function splitGlb(bytes) {
  if (bytes.length < 20 || u32(bytes, 0) !== 0x46546c67) return null;
  const length = Math.min(u32(bytes, 8), bytes.length);
  let offset = 12;
  let json = null;
  let bin = null;
  while (offset + 8 <= length) {
    const chunkLength = u32(bytes, offset);
    const type = u32(bytes, offset + 4);
    const start = offset + 8;
    if (start + chunkLength > length) throw new Error('truncated GLB chunk');
    const data = bytes.subarray(start, start + chunkLength);
    if (json === null && type === 0x4e4f534a) json = JSON.parse(new TextDecoder().decode(data));
    else if (bin === null && type === 0x004e4942) bin = data;
    offset = start + Math.ceil(chunkLength / 4) * 4;
  }
  if (!json) throw new Error('GLB without a JSON chunk');
  return { json, bin };
}

function assembleGlb(json, bin) {
  let text = new TextEncoder().encode(JSON.stringify(json));
  const jsonLength = Math.ceil(text.length / 4) * 4;
  const binLength = Math.ceil(bin.length / 4) * 4;
  const total = 12 + 8 + jsonLength + (binLength ? 8 + binLength : 0);
  const out = new Uint8Array(total);
  const view = new DataView(out.buffer);
  view.setUint32(0, 0x46546c67, true);
  view.setUint32(4, 2, true);
  view.setUint32(8, total, true);
  view.setUint32(12, jsonLength, true);
  view.setUint32(16, 0x4e4f534a, true);
  out.fill(0x20, 20, 20 + jsonLength);
  out.set(text, 20);
  if (binLength) {
    const at = 20 + jsonLength;
    view.setUint32(at, binLength, true);
    view.setUint32(at + 4, 0x004e4942, true);
    out.set(bin, at + 8);
  }
  text = null;
  return out;
}

/** True when the document uses EXT_meshopt_compression or KHR_draco_mesh_compression. */
export function usesCompression(bytes) {
  const glb = splitGlb(bytes);
  if (!glb) return false;
  const used = glb.json.extensionsUsed || [];
  return used.includes(MESHOPT) || used.includes(DRACO);
}

const COMPONENTS = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT2: 4, MAT3: 9, MAT4: 16 };

function dracoType(draco, componentType) {
  switch (componentType) {
    case 5120: return [draco.DT_INT8, Int8Array];
    case 5121: return [draco.DT_UINT8, Uint8Array];
    case 5122: return [draco.DT_INT16, Int16Array];
    case 5123: return [draco.DT_UINT16, Uint16Array];
    case 5125: return [draco.DT_UINT32, Uint32Array];
    default: return [draco.DT_FLOAT32, Float32Array];
  }
}

// One Draco primitive: each attribute and the indices into new tightly packed bufferViews.
function decodeDracoPrimitive(draco, json, readView, addView, primitive, where) {
  const ext = primitive.extensions[DRACO];
  const data = readView(ext.bufferView);
  const decoder = new draco.Decoder();
  const mesh = new draco.Mesh();
  try {
    const status = decoder.DecodeArrayToMesh(data, data.byteLength, mesh);
    if (!status.ok() || mesh.ptr === 0) throw new Error(`${where}: Draco data is corrupt (${status.error_msg()})`);
    const points = mesh.num_points();
    for (const [name, uniqueId] of Object.entries(ext.attributes || {})) {
      const accessorIndex = primitive.attributes[name];
      const accessor = json.accessors[accessorIndex];
      if (!accessor) throw new Error(`${where}: attribute ${name} has no accessor`);
      const attribute = decoder.GetAttributeByUniqueId(mesh, uniqueId);
      if (!attribute || attribute.ptr === 0) throw new Error(`${where}: no Draco attribute ${uniqueId} (${name})`);
      const components = COMPONENTS[accessor.type];
      const [dataType, ArrayType] = dracoType(draco, accessor.componentType);
      const byteLength = points * components * ArrayType.BYTES_PER_ELEMENT;
      const ptr = draco._malloc(byteLength);
      try {
        decoder.GetAttributeDataArrayForAllPoints(mesh, attribute, dataType, byteLength, ptr);
        const bytes = new Uint8Array(draco.HEAPU8.buffer, ptr, byteLength).slice();
        // Draco's quantization moves values a little: min / max are those of the decoded data.
        if (accessor.min || accessor.max) {
          const values = new ArrayType(bytes.buffer);
          const min = new Array(components).fill(Infinity);
          const max = new Array(components).fill(-Infinity);
          for (let i = 0; i < values.length; i++) {
            const c = i % components;
            if (values[i] < min[c]) min[c] = values[i];
            if (values[i] > max[c]) max[c] = values[i];
          }
          const exact = ArrayType === Float32Array ? (v) => Math.fround(v) : (v) => v;
          accessor.min = min.map(exact);
          accessor.max = max.map(exact);
        }
        accessor.bufferView = addView(bytes, 0);
        accessor.byteOffset = 0;
        accessor.count = points;
      } finally {
        draco._free(ptr);
      }
    }
    if (primitive.indices !== undefined) {
      const accessor = json.accessors[primitive.indices];
      const faces = mesh.num_faces();
      const wide = accessor.componentType === 5125;
      const byteLength = faces * 3 * (wide ? 4 : 2);
      const ptr = draco._malloc(byteLength);
      try {
        if (wide) decoder.GetTrianglesUInt32Array(mesh, byteLength, ptr);
        else decoder.GetTrianglesUInt16Array(mesh, byteLength, ptr);
        accessor.bufferView = addView(new Uint8Array(draco.HEAPU8.buffer, ptr, byteLength).slice(), 0);
        accessor.byteOffset = 0;
        accessor.count = faces * 3;
      } finally {
        draco._free(ptr);
      }
    }
  } finally {
    draco.destroy(mesh);
    draco.destroy(decoder);
  }
  delete primitive.extensions[DRACO];
  if (Object.keys(primitive.extensions).length === 0) delete primitive.extensions;
}

/**
 * Returns the .glb bytes with meshopt and Draco decoded (the input itself when it uses neither).
 * decoders: { meshopt, draco } as described above; a missing decoder for a used extension is an
 * error naming the extension.
 */
export function decodeCompressedGlb(bytes, decoders = {}) {
  const glb = splitGlb(bytes);
  if (!glb) return bytes;
  const { json } = glb;
  const used = json.extensionsUsed || [];
  const hasMeshopt = used.includes(MESHOPT);
  const hasDraco = used.includes(DRACO);
  if (!hasMeshopt && !hasDraco) return bytes;
  if (hasMeshopt && !decoders.meshopt) throw new Error(`the file uses ${MESHOPT}: pass decoders.meshopt (MeshoptDecoder from npm meshoptimizer)`);
  if (hasDraco && !decoders.draco) throw new Error(`the file uses ${DRACO}: pass decoders.draco (the draco3d decoder module)`);
  const buffers = json.buffers || [];
  for (let i = 1; i < buffers.length; i++) {
    if (!buffers[i].extensions?.[MESHOPT]?.fallback) throw new Error(`buffer ${i} is not in the GLB: only single-buffer .glb files are decoded here`);
  }
  const pieces = [glb.bin ? glb.bin.subarray(0, buffers[0]?.byteLength ?? glb.bin.length) : new Uint8Array(0)];
  let size = pieces[0].length;
  const views = json.bufferViews || [];
  const addView = (data, byteStride) => {
    const pad = (4 - (size % 4)) % 4;
    if (pad) { pieces.push(new Uint8Array(pad)); size += pad; }
    const view = { buffer: 0, byteOffset: size, byteLength: data.length };
    if (byteStride) view.byteStride = byteStride;
    pieces.push(data);
    size += data.length;
    views.push(view);
    return views.length - 1;
  };
  const readView = (index) => {
    const v = views[index];
    if (!v || v.buffer !== 0 || !glb.bin) throw new Error(`bufferView ${index} has no data in the GLB`);
    return glb.bin.subarray(v.byteOffset || 0, (v.byteOffset || 0) + v.byteLength);
  };
  const decodedViews = [];
  if (hasMeshopt) {
    views.forEach((view, index) => {
      const ext = view.extensions?.[MESHOPT];
      if (!ext) return;
      if (ext.buffer !== 0 || !glb.bin) throw new Error(`bufferView ${index} (${MESHOPT}): its data is not in the GLB`);
      const source = glb.bin.subarray(ext.byteOffset || 0, (ext.byteOffset || 0) + ext.byteLength);
      const target = new Uint8Array(ext.count * ext.byteStride);
      decoders.meshopt.decodeGltfBuffer(target, ext.count, ext.byteStride, source, ext.mode, ext.filter || 'NONE');
      decodedViews.push([index, target.subarray(0, view.byteLength)]);
    });
  }
  for (const [index, data] of decodedViews) {
    const view = views[index];
    const pad = (4 - (size % 4)) % 4;
    if (pad) { pieces.push(new Uint8Array(pad)); size += pad; }
    view.buffer = 0;
    view.byteOffset = size;
    delete view.extensions[MESHOPT];
    if (Object.keys(view.extensions).length === 0) delete view.extensions;
    pieces.push(data);
    size += data.length;
  }
  if (hasDraco) {
    (json.meshes || []).forEach((mesh, m) => mesh.primitives.forEach((primitive, p) => {
      if (primitive.extensions?.[DRACO]) {
        decodeDracoPrimitive(decoders.draco, json, readView, addView, primitive, `mesh ${m} primitive ${p} (${DRACO})`);
      }
    }));
  }
  const bin = new Uint8Array(Math.ceil(size / 4) * 4);
  let at = 0;
  for (const piece of pieces) { bin.set(piece, at); at += piece.length; }
  json.buffers = [{ ...(buffers[0] || {}), byteLength: bin.length }];
  delete json.buffers[0].uri;
  json.bufferViews = views;
  for (const key of ['extensionsUsed', 'extensionsRequired']) {
    if (!json[key]) continue;
    json[key] = json[key].filter((e) => e !== MESHOPT && e !== DRACO);
    if (json[key].length === 0) delete json[key];
  }
  return assembleGlb(json, bin);
}
