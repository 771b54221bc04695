// The GoogleTest suite compiled with Emscripten (wasm/CMakeLists.txt, NODERAWFS for ../shared and
// the repository) and run under Node: the core behaves the same in WebAssembly.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import { join, resolve } from 'node:path';
import { wasmDist } from './helpers.mjs';

const suite = join(resolve(wasmDist, '..'), 'wasm', 'tests', 'egomap_tests_wasm.cjs');
// Tests that cannot run (or are known to differ) in this WebAssembly build, with the reason
// (wasm/README.md lists them too).
const EXCLUDED = [
  // They run the native `egomap` program (a child process): there is none inside wasm.
  'Cli*',
  // They load every file of ../shared, including the two EXT_meshopt_compression ones, which need
  // Debian's native meshoptimizer (load.test.mjs checks the wasm build's clear error instead).
  'HumanoidSharedData.*',
  // Byte-exact regeneration of the assets: the generator's floats depend on the libm (glibc
  // natively, musl in wasm), so the wasm bytes differ from the committed ones.
  'AssetsTest.RegeneratedFilesEqualTheCommittedOnes',
  // They start std::threads: this build has no pthreads (RetargetMany.* runs, serially).
  'Threads.*',
];

test('the GoogleTest suite passes under Node', { skip: !existsSync(suite) && `missing ${suite}` },
  () => {
    const r = spawnSync(process.execPath, [suite, `--gtest_filter=-${EXCLUDED.join(':')}`,
      '--gtest_brief=1'], { encoding: 'utf8', maxBuffer: 256 << 20, timeout: 1500_000 });
    const tail = (r.stdout + r.stderr).split('\n').slice(-40).map((l) => l.slice(0, 300))
      .join('\n');
    assert.equal(r.status, 0, tail);
    assert.match(r.stdout, /\[  PASSED  \] \d+ tests?/);
  });
