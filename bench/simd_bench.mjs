// WebAssembly SIMD128 against the plain build and native, as ratios measured in one run:
// performer -> child, the clapping motion, one retargeter, sampleClip + retarget per frame (what
// the CLI's RetargetClip times natively). CPU time, not wall time (the machine is shared): Node,
// both builds in this process, process.cpuUsage() around each loop, rounds interleaved, best
// round kept; Chromium (headless, playwright-core), web/crowd/index.html?n=1 for each build, the
// renderer main thread's ThreadTime (DevTools Performance.getMetrics) around window.crowdLoop;
// native, `egomap batch`'s retargetFramesPerCpuSecond (thread CPU time of RetargetClip).
// Usage: node bench/simd_bench.mjs [--frames N] [--rounds R] [--no-browser]
//   (EGOMAP_WASM_DIST, EGOMAP_CLI, CHROMIUM as for the other benches). Prints a table and JSON.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const args = process.argv.slice(2);
const option = (name, fallback) => {
  const i = args.indexOf(`--${name}`);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : fallback;
};
const frames = Number(option('frames', 3000));
const rounds = Number(option('rounds', 5));
const dist = resolve(root, process.env.EGOMAP_WASM_DIST || 'build/wasm/dist');
const cli = resolve(root, process.env.EGOMAP_CLI || 'build/native/bin/egomap');
const source = join(root, 'assets/characters/performer.glb');
const target = join(root, 'assets/characters/child.glb');
const motion = join(root, 'assets/motions/clapping.glb');
const bytes = (p) => new Uint8Array(readFileSync(p));

const { createEgomap } = await import(pathToFileURL(join(dist, 'egomap.js')).href);

async function nodeLoop(simd) {
  const egomap = await createEgomap({ simd });
  const sourceAsset = egomap.loadAsset(bytes(source), '', 'performer.glb');
  const targetAsset = egomap.loadAsset(bytes(target), '', 'child.glb');
  const motionAsset = egomap.loadAsset(bytes(motion), '', 'clapping.glb');
  const s = egomap.buildCharacter(sourceAsset, { name: 'performer' });
  const t = egomap.buildCharacter(targetAsset, { name: 'child' });
  const clip = egomap.remapClip(motionAsset, 0, s);
  const r = egomap.createRetargeter(s, t, { debug: false });
  const run = (count) => {
    const start = process.cpuUsage();
    for (let f = 0; f < count; f++) {
      r.sampleClip(clip, (f % clip.frameCount) / clip.frameRate);
      r.retarget();
    }
    const used = process.cpuUsage(start);
    return (used.user + used.system) / 1e3 / count;
  };
  run(600);  // tier-up
  return { run, simd: egomap.simd };
}

function nativeMsPerFrame() {
  const dir = mkdtempSync(join(tmpdir(), 'egomap-simd-bench-'));
  // The same clip 20 times (20 outputs) so that the thread CPU time is well above its resolution.
  const lines = Array.from({ length: 20 }, (_, i) => JSON.stringify({ source, motion, target,
    out: `${i}.glb` }));
  writeFileSync(join(dir, 'm.jsonl'), `${lines.join('\n')}\n`);
  const r = spawnSync(cli, ['batch', join(dir, 'm.jsonl'), '--out', join(dir, 'out'), '--jobs', '1',
    '--progress', 'json'], { encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`native: ${r.stderr}`);
  const summary = JSON.parse(r.stdout.trim().split('\n').pop());
  rmSync(dir, { recursive: true, force: true });
  return 1e3 / summary.retargetFramesPerCpuSecond;
}

const plain = await nodeLoop(false);
const simd = await nodeLoop(true);
const best = { nodePlain: Infinity, nodeSimd: Infinity, native: Infinity };
for (let k = 0; k < rounds; k++) {
  best.nodePlain = Math.min(best.nodePlain, plain.run(frames));
  best.nodeSimd = Math.min(best.nodeSimd, simd.run(frames));
  best.native = Math.min(best.native, nativeMsPerFrame());
}

if (!args.includes('--no-browser')) {
  const { openBrowserSession } = await import('../tools/browser_session.mjs');
  const session = await openBrowserSession({ wasmDir: dist,
    profilePrefix: 'egomap-simd-chromium-' });
  const { baseUrl, context } = session;
  try {
    best.chromiumPlain = Infinity;
    best.chromiumSimd = Infinity;
    for (let k = 0; k < Math.min(rounds, 3); k++) {
      for (const [key, flag] of [['chromiumPlain', 'false'], ['chromiumSimd', 'true']]) {
        const page = await context.newPage();
        await page.goto(`${baseUrl}web/crowd/index.html?n=1&frames=600&simd=${flag}&keep=1`);
        await page.waitForFunction(() => window.result, null, { timeout: 300_000 });
        const r = await page.evaluate(() => window.result);
        if (r.error) throw new Error(r.error);
        const cdp = await context.newCDPSession(page);
        await cdp.send('Performance.enable');
        const threadTime = async () => (await cdp.send('Performance.getMetrics')).metrics
          .find((m) => m.name === 'ThreadTime').value;
        const t0 = await threadTime();
        await page.evaluate((count) => window.crowdLoop(count), frames);
        const seconds = (await threadTime()) - t0;
        best[key] = Math.min(best[key], (1e3 * seconds) / frames);
        await page.close();
      }
    }
  } finally {
    await session.close();
  }
}

const ratios = {
  nodeSimdOverNative: best.nodeSimd / best.native,
  nodePlainOverNative: best.nodePlain / best.native,
  nodePlainOverSimd: best.nodePlain / best.nodeSimd,
};
if (best.chromiumSimd) {
  ratios.chromiumSimdOverNative = best.chromiumSimd / best.native;
  ratios.chromiumPlainOverNative = best.chromiumPlain / best.native;
  ratios.chromiumPlainOverSimd = best.chromiumPlain / best.chromiumSimd;
}
console.log('egomap SIMD bench: performer -> child, clapping, CPU time per frame (best round)');
for (const [k, v] of Object.entries(best)) console.log(`${k.padEnd(16)} ${(v * 1000).toFixed(1)} us`);
for (const [k, v] of Object.entries(ratios)) console.log(`${k.padEnd(24)} ${v.toFixed(2)}x`);
console.log(JSON.stringify({ frames, rounds, usPerFrame: Object.fromEntries(
  Object.entries(best).map(([k, v]) => [k, v * 1000])), ratios }));
