// Shared helpers of the Node tests of the WebAssembly module (run with `node --test tests/node`).
import { existsSync, readFileSync, readdirSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

export const repoRoot = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
export const wasmDist = resolve(repoRoot, process.env.EGOMAP_WASM_DIST || 'build/wasm/dist');
export const sharedData = resolve(process.env.EGOMAP_SHARED_DIR || join(repoRoot, '..', 'shared'),
  'data');
export const haveSharedData = existsSync(join(sharedData, 'SOURCES.md'));
// The native CLI built by stage 10 (scripts/test.d/10-native.sh); EGOMAP_CLI overrides.
export const nativeCli = resolve(repoRoot, process.env.EGOMAP_CLI || 'build/native/bin/egomap');

let apiPromise = null;
/** The egomap API, loaded once per test file. */
export function loadEgomap() {
  if (!apiPromise) {
    const url = new URL(`file://${join(wasmDist, 'egomap.js')}`);
    apiPromise = import(url.href).then((m) => m.createEgomap());
  }
  return apiPromise;
}

export function readBytes(path) {
  const b = readFileSync(path);
  return new Uint8Array(b.buffer, b.byteOffset, b.byteLength);
}

/** Files under `folder` whose names end with one of `extensions` (sorted, full paths). */
export function listFiles(folder, extensions) {
  if (!existsSync(folder)) return [];
  return readdirSync(folder).filter((n) => extensions.some((e) => n.toLowerCase().endsWith(e)))
    .sort().map((n) => join(folder, n));
}

/** Runs the native CLI; returns {status, stdout, stderr}. */
export function runCli(args) {
  const r = spawnSync(nativeCli, args, { encoding: 'utf8', maxBuffer: 256 << 20 });
  if (r.error) throw r.error;
  return { status: r.status, stdout: r.stdout, stderr: r.stderr };
}

/** Global positions of every joint from local TRS arrays (parents before children). */
export function forwardKinematics(parents, rotations, translations, scales) {
  const n = parents.length;
  const world = new Float64Array(16 * n);
  const local = new Float64Array(16);
  for (let i = 0; i < n; i++) {
    composeTrs(local, rotations, translations, scales, i);
    const p = parents[i];
    if (p < 0) world.set(local, 16 * i);
    else multiply(world, 16 * i, world, 16 * p, local, 0);
  }
  return world;
}

function composeTrs(out, r, t, s, i) {
  const x = r[4 * i], y = r[4 * i + 1], z = r[4 * i + 2], w = r[4 * i + 3];
  const sx = s[3 * i], sy = s[3 * i + 1], sz = s[3 * i + 2];
  // Column-major T * R * S.
  out[0] = (1 - 2 * (y * y + z * z)) * sx;
  out[1] = 2 * (x * y + z * w) * sx;
  out[2] = 2 * (x * z - y * w) * sx;
  out[3] = 0;
  out[4] = 2 * (x * y - z * w) * sy;
  out[5] = (1 - 2 * (x * x + z * z)) * sy;
  out[6] = 2 * (y * z + x * w) * sy;
  out[7] = 0;
  out[8] = 2 * (x * z + y * w) * sz;
  out[9] = 2 * (y * z - x * w) * sz;
  out[10] = (1 - 2 * (x * x + y * y)) * sz;
  out[11] = 0;
  out[12] = t[3 * i];
  out[13] = t[3 * i + 1];
  out[14] = t[3 * i + 2];
  out[15] = 1;
}

function multiply(out, o, a, ao, b, bo) {
  const tmp = new Float64Array(16);
  for (let c = 0; c < 4; c++) {
    for (let r = 0; r < 4; r++) {
      let sum = 0;
      for (let k = 0; k < 4; k++) sum += a[ao + 4 * k + r] * b[bo + 4 * c + k];
      tmp[4 * c + r] = sum;
    }
  }
  out.set(tmp, o);
}

/** A character + motion pair for retargeting tests: shipped assets first, else ../shared. */
export function retargetCase() {
  const performer = join(repoRoot, 'assets', 'characters', 'performer.glb');
  const motions = listFiles(join(repoRoot, 'assets', 'motions'), ['.glb']);
  const child = join(repoRoot, 'assets', 'characters', 'child.glb');
  if (existsSync(performer) && motions.length > 0 && existsSync(child)) {
    return { source: performer, motion: motions[0], target: child };
  }
  if (haveSharedData) {
    return { source: join(sharedData, 'characters', 'khronos_RiggedFigure.glb'), motion: null,
      target: join(sharedData, 'characters', 'stamenov_girl.glb') };
  }
  return null;
}
