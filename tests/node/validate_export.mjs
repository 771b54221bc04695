// The Khronos validator on what `egomap retarget` writes (docs/io-gltf.md "Export"): for every
// humanoid character in assets/ and ../shared/data, the output (.glb, or .vrm for a VRM) may have
// no error or warning code more often than the input has it; the .gltf, animation-only and .vrma
// outputs must have no error.
// Usage: node validate_export.mjs <egomap binary> <output dir>
import { spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, readdirSync, readFileSync, rmSync } from 'node:fs';
import { basename, dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import validator from 'gltf-validator';

const [cli, outDir] = process.argv.slice(2);
if (!cli || !outDir) {
  console.error('usage: node validate_export.mjs <egomap binary> <output dir>');
  process.exit(2);
}
const root = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const shared = resolve(root, '../shared/data');
rmSync(outDir, { recursive: true, force: true });
mkdirSync(outDir, { recursive: true });

async function validate(file) {
  const report = await validator.validateBytes(new Uint8Array(readFileSync(file)), {
    uri: basename(file),
    maxIssues: 0,
    externalResourceFunction: (uri) =>
      Promise.resolve(new Uint8Array(readFileSync(join(dirname(file), decodeURIComponent(uri))))),
  });
  const counts = {};
  for (const m of report.issues.messages) {
    if (m.severity > 1) continue;
    const key = `${m.severity === 0 ? 'error' : 'warning'} ${m.code}`;
    counts[key] = (counts[key] ?? 0) + 1;
  }
  return { counts, errors: report.issues.numErrors, messages: report.issues.messages };
}

function retarget(target, out, extra = []) {
  const run = spawnSync(
    cli,
    ['retarget', '--source', join(root, 'assets/motions/hand_over_mouth.glb'), '--target', target,
      '--out', out, ...extra],
    { encoding: 'utf8' },
  );
  return run;
}

const targets = readdirSync(join(root, 'assets/characters')).map((f) => join(root, 'assets/characters', f));
if (existsSync(join(shared, 'characters'))) {
  for (const f of readdirSync(join(shared, 'characters')))
    if (/\.(glb|vrm)$/.test(f)) targets.push(join(shared, 'characters', f));
}

let failed = 0;
let checked = 0;
for (const target of targets.sort()) {
  const name = basename(target).replace(/\.[^.]+$/, '');
  const isVrm = target.endsWith('.vrm');
  const out = join(outDir, `${name}.${isVrm ? 'vrm' : 'glb'}`);
  const run = retarget(target, out);
  if (run.status !== 0) {
    // Non-humanoids (the fox) are refused by the retargeter; that is not an export matter.
    console.log(`${name}: not retargeted (${run.stderr.trim()})`);
    if (!/humanoid|missing|required/i.test(run.stderr)) failed += 1;
    continue;
  }
  const before = await validate(target);
  const after = await validate(out);
  const added = Object.entries(after.counts).filter(([k, n]) => n > (before.counts[k] ?? 0));
  console.log(`${name}: input ${JSON.stringify(before.counts)}, output ${JSON.stringify(after.counts)}`);
  if (added.length > 0) {
    failed += 1;
    console.log(`  new: ${JSON.stringify(added)}`);
  }
  checked += 1;
}

// The other glTF outputs of one character: .gltf beside its .bin, animation only, VRMA.
const child = join(root, 'assets/characters/child.glb');
for (const [file, extra] of [
  ['child.gltf', []],
  ['child_anim.glb', ['--animation-only']],
  ['child.vrma', []],
]) {
  const out = join(outDir, file);
  const run = retarget(child, out, extra);
  if (run.status !== 0) {
    console.log(`${file}: ${run.stderr.trim()}`);
    failed += 1;
    continue;
  }
  const r = await validate(out);
  console.log(`${file}: ${JSON.stringify(r.counts)}`);
  if (r.errors > 0) failed += 1;
  checked += 1;
}
console.log(`${checked} checked, ${failed} failed`);
process.exit(failed === 0 && checked >= 9 ? 0 : 1);
