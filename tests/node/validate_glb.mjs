// Runs the Khronos glTF validator on the .glb files egomap writes (docs/io-gltf.md).
// Usage: node validate_glb.mjs <egomap_tests binary> <output dir>
// The test binary is run first with --gtest_filter=GltfWriter.WritesFilesForValidator, which
// writes the files into <output dir>; then every .glb there must validate with zero errors.
import { spawnSync } from 'node:child_process';
import { existsSync, readdirSync, readFileSync, unlinkSync } from 'node:fs';
import { join } from 'node:path';
import validator from 'gltf-validator';

const [testBinary, outDir] = process.argv.slice(2);
if (!testBinary || !outDir) {
  console.error('usage: node validate_glb.mjs <egomap_tests binary> <output dir>');
  process.exit(2);
}

// Old outputs are removed so a file the test stopped writing cannot pass by being stale.
if (existsSync(outDir)) {
  for (const f of readdirSync(outDir)) if (f.endsWith('.glb')) unlinkSync(join(outDir, f));
}
const run = spawnSync(testBinary, ['--gtest_filter=GltfWriter.WritesFilesForValidator'], {
  stdio: 'inherit',
  env: { ...process.env, EGOMAP_VALIDATOR_DIR: outDir },
});
if (run.status !== 0) {
  console.error(`${testBinary} failed to write the files (exit ${run.status})`);
  process.exit(1);
}

const files = (existsSync(outDir) ? readdirSync(outDir) : []).filter((f) => f.endsWith('.glb')).sort();
if (files.length === 0) {
  console.error(`no .glb files in ${outDir}`);
  process.exit(1);
}

const severityName = ['error', 'warning', 'info', 'hint'];
let passed = 0;
let failed = 0;
for (const file of files) {
  const bytes = new Uint8Array(readFileSync(join(outDir, file)));
  const report = await validator.validateBytes(bytes, { uri: file, maxIssues: 0 });
  const { numErrors, numWarnings, numInfos } = report.issues;
  console.log(`${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos`);
  for (const m of report.issues.messages) {
    if (m.severity > 1) continue;
    console.log(`  ${severityName[m.severity]} ${m.code} ${m.pointer ?? ''}: ${m.message}`);
  }
  if (numErrors === 0) {
    passed += 1;
  } else {
    failed += 1;
  }
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
