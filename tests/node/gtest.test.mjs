// The GoogleTest suite compiled with Emscripten (wasm/CMakeLists.txt, NODERAWFS for ../shared and
// the repository) and run under Node: the core behaves the same in WebAssembly.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import { join, resolve } from 'node:path';
import { wasmDist } from './helpers.mjs';

const suite = join(resolve(wasmDist, '..'), 'wasm', 'tests', 'egomap_tests_wasm.cjs');
// Tests that cannot run in this WebAssembly build, with the reason (wasm/README.md lists them).
const EXCLUDED = [
  // EXT_meshopt_compression is decoded by Debian's libmeshoptimizer, which the wasm build lacks.
  '*Meshopt*',
  '*ValidMeshopt*',
];

test('the GoogleTest suite passes under Node', { skip: !existsSync(suite) && `missing ${suite}` },
  () => {
    const r = spawnSync(process.execPath, [suite, `--gtest_filter=-${EXCLUDED.join(':')}`,
      '--gtest_brief=1'], { encoding: 'utf8', maxBuffer: 256 << 20, timeout: 1500_000 });
    const tail = (r.stdout + r.stderr).split('\n').slice(-40).join('\n');
    assert.equal(r.status, 0, tail);
    assert.match(r.stdout, /\[  PASSED  \] \d+ tests?/);
  });
