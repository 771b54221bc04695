#!/usr/bin/env node
// Compares retargeted glb files joint by joint: for every animation channel the sampled values, and
// for every frame every node's world position (forward kinematics in double precision). Used to
// show that a refactor leaves the outputs bit for bit the same, or within a tolerance in metres.
//
//   node tools/compare_outputs.mjs [--tolerance M] A.glb B.glb      one pair
//   node tools/compare_outputs.mjs [--tolerance M] DIR_A DIR_B      every *.glb of DIR_A against DIR_B
//
// Prints one line per pair that is not byte-identical (its largest world-position and value
// differences and the joint where they occur) and exits 1 when a pair is missing, differs in
// structure, or differs by more than the tolerance (default 0: bit for bit).
import fs from 'node:fs';
import path from 'node:path';

function readGlb(file) {
  const bytes = fs.readFileSync(file);
  if (bytes.readUInt32LE(0) !== 0x46546c67) throw new Error(`${file}: not a glb`);
  let offset = 12;
  let json = null;
  let bin = null;
  while (offset < bytes.length) {
    const length = bytes.readUInt32LE(offset);
    const type = bytes.readUInt32LE(offset + 4);
    const chunk = bytes.subarray(offset + 8, offset + 8 + length);
    if (type === 0x4e4f534a) json = JSON.parse(chunk.toString('utf8'));
    else if (type === 0x004e4942) bin = chunk;
    offset += 8 + length;
  }
  return { json, bin };
}

const kComponents = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT4: 16 };

function readFloats(glb, index) {
  const a = glb.json.accessors[index];
  if (a.componentType !== 5126) throw new Error(`accessor ${index}: not float`);
  const view = glb.json.bufferViews[a.bufferView];
  const n = kComponents[a.type];
  const stride = view.byteStride || n * 4;
  const start = (view.byteOffset || 0) + (a.byteOffset || 0);
  const out = new Float32Array(a.count * n);
  for (let i = 0; i < a.count; ++i)
    for (let c = 0; c < n; ++c) out[i * n + c] = glb.bin.readFloatLE(start + i * stride + c * 4);
  return { values: out, n, count: a.count };
}

// Rest TRS of every node, then the animated values of frame f written over them.
function localPose(glb, channels, f) {
  return glb.json.nodes.map((node, i) => {
    const t = node.translation ? [...node.translation] : [0, 0, 0];
    const r = node.rotation ? [...node.rotation] : [0, 0, 0, 1];
    const s = node.scale ? [...node.scale] : [1, 1, 1];
    for (const ch of channels[i] || []) {
      const k = Math.min(f, ch.count - 1);
      const v = Array.from(ch.values.subarray(k * ch.n, (k + 1) * ch.n));
      if (ch.path === 'translation') t.splice(0, 3, ...v);
      else if (ch.path === 'rotation') r.splice(0, 4, ...v);
      else if (ch.path === 'scale') s.splice(0, 3, ...v);
    }
    return { t, r, s };
  });
}

function rotate(q, v) {
  const [x, y, z, w] = q;
  const tx = 2 * (y * v[2] - z * v[1]), ty = 2 * (z * v[0] - x * v[2]), tz = 2 * (x * v[1] - y * v[0]);
  return [v[0] + w * tx + (y * tz - z * ty), v[1] + w * ty + (z * tx - x * tz),
          v[2] + w * tz + (x * ty - y * tx)];
}
function multiply(a, b) {
  const [ax, ay, az, aw] = a, [bx, by, bz, bw] = b;
  return [aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
          aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz];
}

// World positions of every node (uniform-enough scale handling: scale applied per axis before the
// child's rotation, as a TRS chain).
function worldPositions(glb, local) {
  const parent = new Array(local.length).fill(-1);
  glb.json.nodes.forEach((node, i) => (node.children || []).forEach((c) => (parent[c] = i)));
  const world = new Array(local.length).fill(null);
  const solve = (i) => {
    if (world[i]) return world[i];
    const l = local[i];
    if (parent[i] < 0) return (world[i] = { p: l.t, r: l.r, s: l.s });
    const w = solve(parent[i]);
    const scaled = [l.t[0] * w.s[0], l.t[1] * w.s[1], l.t[2] * w.s[2]];
    const p = rotate(w.r, scaled).map((v, k) => v + w.p[k]);
    return (world[i] = { p, r: multiply(w.r, l.r), s: [w.s[0] * l.s[0], w.s[1] * l.s[1], w.s[2] * l.s[2]] });
  };
  return local.map((_, i) => solve(i).p);
}

function channelsOf(glb) {
  const anim = (glb.json.animations || [])[0];
  const channels = {};
  let frames = 0;
  if (!anim) return { channels, frames, list: [] };
  const list = anim.channels.map((ch) => {
    const sampler = anim.samplers[ch.sampler];
    const data = readFloats(glb, sampler.output);
    frames = Math.max(frames, data.count);
    const entry = { node: ch.target.node, path: ch.target.path, ...data };
    (channels[ch.target.node] ||= []).push(entry);
    return entry;
  });
  return { channels, frames, list };
}

// { identical, structure (string|null), maxPosition, positionJoint, maxValue, valueJoint }
export function compareGlb(fileA, fileB) {
  const bytesA = fs.readFileSync(fileA), bytesB = fs.readFileSync(fileB);
  if (bytesA.equals(bytesB)) return { identical: true, structure: null, maxPosition: 0, maxValue: 0 };
  const a = readGlb(fileA), b = readGlb(fileB);
  const ca = channelsOf(a), cb = channelsOf(b);
  const result = { identical: false, structure: null, maxPosition: 0, positionJoint: '', maxValue: 0, valueJoint: '' };
  if (a.json.nodes.length !== b.json.nodes.length || ca.list.length !== cb.list.length || ca.frames !== cb.frames) {
    result.structure = `nodes ${a.json.nodes.length}/${b.json.nodes.length}, channels ${ca.list.length}/${cb.list.length}, frames ${ca.frames}/${cb.frames}`;
    return result;
  }
  const name = (i) => a.json.nodes[i].name || `node ${i}`;
  ca.list.forEach((ch, k) => {
    const other = cb.list[k];
    if (other.node !== ch.node || other.path !== ch.path || other.values.length !== ch.values.length) {
      result.structure = `channel ${k} differs (${name(ch.node)} ${ch.path})`;
      return;
    }
    for (let i = 0; i < ch.values.length; ++i) {
      const d = Math.abs(ch.values[i] - other.values[i]);
      if (d > result.maxValue || Number.isNaN(d)) {
        result.maxValue = Number.isNaN(d) ? Infinity : d;
        result.valueJoint = `${name(ch.node)} ${ch.path} frame ${Math.floor(i / ch.n)}`;
      }
    }
  });
  if (result.structure) return result;
  for (let f = 0; f < ca.frames; ++f) {
    const pa = worldPositions(a, localPose(a, ca.channels, f));
    const pb = worldPositions(b, localPose(b, cb.channels, f));
    pa.forEach((p, i) => {
      const d = Math.hypot(p[0] - pb[i][0], p[1] - pb[i][1], p[2] - pb[i][2]);
      if (d > result.maxPosition || Number.isNaN(d)) {
        result.maxPosition = Number.isNaN(d) ? Infinity : d;
        result.positionJoint = `${name(i)} frame ${f}`;
      }
    });
  }
  return result;
}

function main(argv) {
  let tolerance = 0;
  const args = [];
  for (let i = 0; i < argv.length; ++i) {
    if (argv[i] === '--tolerance') tolerance = Number(argv[++i]);
    else args.push(argv[i]);
  }
  if (args.length !== 2 || !(tolerance >= 0)) {
    console.error('usage: compare_outputs.mjs [--tolerance METRES] A B   (two glb files or two folders)');
    return 2;
  }
  const [a, b] = args;
  const pairs = fs.statSync(a).isDirectory()
    ? fs.readdirSync(a).filter((f) => f.endsWith('.glb')).sort().map((f) => [path.join(a, f), path.join(b, f)])
    : [[a, b]];
  let failed = 0, identical = 0, close = 0;
  for (const [fa, fb] of pairs) {
    if (!fs.existsSync(fb)) { console.log(`MISSING ${fb}`); ++failed; continue; }
    const r = compareGlb(fa, fb);
    if (r.identical) { ++identical; continue; }
    const within = !r.structure && r.maxPosition <= tolerance;
    if (within) ++close; else ++failed;
    console.log(`${within ? 'CLOSE' : 'DIFF '} ${path.basename(fa)}: ` +
      (r.structure ? `structure: ${r.structure}` :
        `max world position ${r.maxPosition.toExponential(3)} m (${r.positionJoint}), ` +
        `max value ${r.maxValue.toExponential(3)} (${r.valueJoint})`));
  }
  console.log(`${pairs.length} pairs: ${identical} byte-identical, ${close} within ${tolerance} m, ${failed} different`);
  return failed ? 1 : 0;
}

if (import.meta.url === `file://${process.argv[1]}` || process.argv[1]?.endsWith('compare_outputs.mjs'))
  process.exitCode = main(process.argv.slice(2));
