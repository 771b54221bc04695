// Writes docs/RESULTS.md from the outputs of scripts/results: `egomap eval` JSON (shipped motions,
// real mocap), Google Benchmark JSON, the WASM benchmarks in Node and Chromium, lscpu.
// usage: node tools/results_report.mjs --shipped S.json [--mocap M.json] [--sweep W.json]
//        --bench B.json [--wasm-node W.json] [--wasm-browser C.json] --lscpu L.txt --seconds N
//        --out OUT.md
import { execSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';

const args = process.argv.slice(2);
const option = (name) => {
  const i = args.indexOf(`--${name}`);
  return i >= 0 && i + 1 < args.length && !args[i + 1].startsWith('--') ? args[i + 1] : '';
};
const readJson = (p) => (p && fs.existsSync(p) ? JSON.parse(fs.readFileSync(p, 'utf8')) : null);
const out = option('out') || 'docs/RESULTS.md';
const outDir = path.dirname(out);
const shipped = readJson(option('shipped'));
const mocap = readJson(option('mocap'));
const sweep = readJson(option('sweep'));
const rigs = readJson(option('rigs'));
const bench = readJson(option('bench'));
const wasmNode = readJson(option('wasm-node'));
const wasmBrowser = readJson(option('wasm-browser'));
const lscpu = option('lscpu') && fs.existsSync(option('lscpu'))
  ? fs.readFileSync(option('lscpu'), 'utf8') : '';
const lscpuField = (name) => {
  const m = new RegExp(`^${name}:\\s*(.*)$`, 'm').exec(lscpu);
  return m ? m[1].trim() : '?';
};
const METHODS = ['egocentric', 'baseline', 'threejs'];
let commit = '?';
try {
  commit = execSync('git rev-parse --short HEAD', { encoding: 'utf8' }).trim();
  if (execSync('git status --porcelain core cli tools', { encoding: 'utf8' }).trim())
    commit += ' with uncommitted changes in core/, cli/ or tools/';
} catch (e) { /* not a git checkout */ }
const pct = (v) => (v === undefined ? '–' : (100 * v).toFixed(2));
const fix = (v, d = 2) => (v === undefined ? '–' : v.toFixed(d));
const stem = (p) => path.basename(p).replace(/\.[^.]+$/, '');
const mean = (xs) => (xs.length ? xs.reduce((a, b) => a + b, 0) / xs.length : 0);

// Kept / measured skin contacts summed over runs (egomap eval's methods.<m>.skin).
function skinKept(ms) {
  const skins = ms.map((x) => x.skin).filter(Boolean);
  const measured = skins.reduce((a, x) => a + x.measured, 0);
  if (!measured) return '–';
  return `${pct(skins.reduce((a, x) => a + x.kept, 0) / measured)} of ${measured}`;
}

const pct1 = (v) => (v === null || v === undefined ? '–' : (100 * v).toFixed(1));

// The body sweep (egomap sweep): skin numbers first, the crude-surface ones beside them.
function sweepSection(doc) {
  const rows = [];
  const o = doc.overall;
  const bodies = doc.bodies || [];
  const classes = Object.keys(doc.classes || {});
  rows.push(`${bodies.length} generated bodies (${doc.perClass} per class, ${classes.length} classes) `
    + `and ${(doc.characters || []).filter((c) => c.summary).length} real characters; every shipped `
    + `motion (${doc.motions.length}); contacts measured on ${doc.stride === 1 ? 'every frame' : `one frame in ${doc.stride}`}`
    + '. **Skin**: the source part pairs within 1 cm on the performer\'s skin, kept on the target '
    + `when its skin gap is <= ${(100 * doc.keptGapShare).toFixed(1)} % of its height and its depth <= `
    + `${(100 * doc.keptExtraDepth).toFixed(1)} cm beyond the source's (docs/evaluation.md "Contact on the skin"). `
    + '**Crude**: the joints in contact by the crude-surface metric below, kept when their contact '
    + 'error is <= 1.5 % H.');
  rows.push('');
  rows.push('Acceptance target (not asserted while unmet): >= 95 % kept overall, >= 90 % '
    + 'on every class, never below the baseline on any body.');
  rows.push('');
  rows.push('| | skin kept, egocentric (%) | skin kept, baseline (%) | skin contacts | crude kept, '
    + 'egocentric (%) | crude kept, baseline (%) | bodies below the baseline (skin) |');
  rows.push('|---|---|---|---|---|---|---|');
  const below = (list) => list.filter((b) => b.summary.egocentricKept < b.summary.baselineKept).length;
  rows.push(`| **all bodies** | **${pct1(o.egocentric)}** | ${pct1(o.baseline)} | ${o.measured} | `
    + `${pct1(o.crudeEgocentric)} | ${pct1(o.crudeBaseline)} | ${doc.bodiesBelowBaseline} of ${bodies.length} |`);
  for (const name of classes) {
    const c = doc.classes[name];
    const members = bodies.filter((b) => b.class === name);
    rows.push(`| ${name} | ${pct1(c.egocentric)} | ${pct1(c.baseline)} | ${c.measured} | `
      + `${pct1(c.crudeEgocentric)} | ${pct1(c.crudeBaseline)} | ${below(members)} of ${members.length} |`);
  }
  rows.push('');
  rows.push('Real characters (../shared/data/characters):');
  rows.push('');
  rows.push('| character | height (m) | skin kept, egocentric (%) | skin kept, baseline (%) | skin '
    + 'contacts | crude kept, egocentric (%) | crude kept, baseline (%) |');
  rows.push('|---|---|---|---|---|---|---|');
  for (const c of doc.characters || []) {
    if (!c.summary) {
      rows.push(`| ${c.name} | not measured: ${String(c.error).replace(/\|/g, '/').slice(0, 120)} | | | | | |`);
      continue;
    }
    const s = c.summary;
    rows.push(`| ${c.name} | ${c.height.toFixed(2)} | ${pct1(s.egocentric)} | ${pct1(s.baseline)} | `
      + `${s.measured} | ${pct1(s.crudeEgocentric)} | ${pct1(s.crudeBaseline)} |`);
  }
  // Per motion over all bodies: where the misses are.
  rows.push('');
  rows.push('Per motion, over all generated bodies (skin kept %, egocentric / baseline; worst gap % H '
    + 'and worst depth beyond the source\'s, cm, egocentric):');
  rows.push('');
  rows.push('| motion | kept ego / base (%) | contacts | worst gap (% H) | worst extra depth (cm) |');
  rows.push('|---|---|---|---|---|');
  for (const motion of doc.motions) {
    let m = 0, ke = 0, kb = 0, gap = 0, depth = 0;
    for (const b of bodies) {
      const r = b.runs.find((x) => x.motion === motion);
      if (!r) continue;
      m += r.egocentric.measured;
      ke += r.egocentric.kept;
      kb += r.baseline.kept;
      gap = Math.max(gap, r.egocentric.maxGapShare);
      depth = Math.max(depth, r.egocentric.maxExtraDepth);
    }
    rows.push(`| ${motion} | ${m ? pct1(ke / m) : '–'} / ${m ? pct1(kb / m) : '–'} | ${m} | `
      + `${(100 * gap).toFixed(1)} | ${(100 * depth).toFixed(1)} |`);
  }
  return rows.join('\n');
}

function summary(doc) {
  const rows = [];
  const runs = doc ? doc.runs : [];
  const methods = METHODS.filter((m) => runs.some((r) => r.methods[m]));
  rows.push('| method | mean contact error (% H) | max contact error (% H) | max trunk penetration '
    + '(% H) | max capsule penetration (% H) | order violations / frame | fidelity mean / max (deg) '
    + '| max jump (% H / frame) | planted-foot height (% H) | foot slide (% H / frame) '
    + '| CPU ms / frame | skin contacts kept (%) |');
  rows.push('|---|---|---|---|---|---|---|---|---|---|---|---|');
  for (const m of methods) {
    const ms = runs.map((r) => r.methods[m]).filter(Boolean);
    const withContact = ms.filter((x) => x.contactSamples > 0);
    rows.push(`| ${m} | ${pct(mean(withContact.map((x) => x.meanContactError)))} | `
      + `${pct(Math.max(...ms.map((x) => x.maxContactError)))} | `
      + `${pct(Math.max(...ms.map((x) => x.maxTrunkPenetration)))} | `
      + `${pct(Math.max(...ms.map((x) => x.maxCapsulePenetration)))} | `
      + `${fix(mean(ms.map((x) => x.meanOrderViolations)))} | `
      + `${fix(mean(ms.map((x) => x.fidelityMeanDegrees)), 1)} / `
      + `${fix(Math.max(...ms.map((x) => x.fidelityMaxDegrees)), 1)} | `
      + `${pct(Math.max(...ms.map((x) => x.maxJump)))} | `
      + `${pct(mean(ms.map((x) => x.meanFootHeight)))} | `
      + `${pct(mean(ms.map((x) => x.meanFootSlide)))} | `
      + `${fix(mean(ms.map((x) => x.cpuMsPerFrame)), 3)} | ${skinKept(ms)} |`);
  }
  const compared = runs.filter((r) => r.methods.egocentric.contactSamples > 0);
  const diff = (r) => r.methods.egocentric.meanContactError - r.methods.baseline.meanContactError;
  const wins = compared.filter((r) => diff(r) < -1e-5).length;
  const losses = compared.filter((r) => diff(r) > 1e-5).length;
  rows.push('');
  rows.push(`Means over the ${runs.length} motion × character runs (maxima for the max columns); `
    + `contact error over the ${compared.length} runs with source contact. The egocentric mode has `
    + `a lower mean contact error than the baseline in **${wins} of ${compared.length}** runs, a `
    + `higher one in ${losses}, equal (within 0.001 % H, e.g. a character onto itself) in `
    + `${compared.length - wins - losses}.`);
  return rows.join('\n');
}

function perRun(doc) {
  const rows = [];
  rows.push('| motion → character | frames | contact error ego / base / three.js (% H) | trunk '
    + 'penetration ego / base / three.js (max, % H) | order viol. ego / base / three.js | fidelity '
    + 'ego mean / max (deg) | foot height ego / base / three.js (% H) | plot |');
  rows.push('|---|---|---|---|---|---|---|---|');
  for (const r of doc.runs) {
    const g = (m, k) => (r.methods[m] ? r.methods[m][k] : undefined);
    const svg = r.svg ? `[svg](${path.relative(outDir, r.svg)})` : '';
    const frames = r.stride > 1 ? `${r.frames} (1 in ${r.stride})` : `${r.frames}`;
    const contact = g('egocentric', 'contactSamples') > 0
      ? METHODS.map((m) => pct(g(m, 'meanContactError'))).join(' / ') : 'no contact';
    rows.push(`| ${stem(r.motion)} → ${stem(r.target)} | ${frames} | ${contact} | `
      + `${METHODS.map((m) => pct(g(m, 'maxTrunkPenetration'))).join(' / ')} | `
      + `${METHODS.map((m) => fix(g(m, 'meanOrderViolations'))).join(' / ')} | `
      + `${fix(g('egocentric', 'fidelityMeanDegrees'), 1)} / `
      + `${fix(g('egocentric', 'fidelityMaxDegrees'), 1)} | `
      + `${METHODS.map((m) => pct(g(m, 'meanFootHeight'))).join(' / ')} | ${svg} |`);
  }
  return rows.join('\n');
}

// Feet and legs (core/include/egomap/foot_metrics.h), egocentric against the baseline per run.
function feetSection(doc) {
  if (!doc) return 'not run';
  const rows = [];
  rows.push('| motion → character | on | planted foot-frames | planted height ego / base (% H) | '
    + 'max below floor ego / base (cm) | slide ego / base / source (H/s) | leg drift ego, leg-free '
    + 'frames (mean / max deg, frames) |');
  rows.push('|---|---|---|---|---|---|---|');
  let heightWins = 0, slideWins = 0, compared = 0, worstDrift = 0;
  for (const r of doc.runs) {
    const e = r.methods.egocentric && r.methods.egocentric.feet;
    const b = r.methods.baseline && r.methods.baseline.feet;
    if (!e || !b) continue;
    if (e.plantedSamples > 0) {
      ++compared;
      if (e.meanPlantedHeight < b.meanPlantedHeight) ++heightWins;
      if (e.slidePerSecond < b.slidePerSecond) ++slideWins;
    }
    if (e.legFreeFrames > 0) worstDrift = Math.max(worstDrift, e.legDriftMeanDegrees);
    rows.push(`| ${stem(r.motion)} → ${stem(r.target)} | ${e.onSkin ? 'skin' : 'heel/toe'} | `
      + `${e.plantedSamples} | ${pct(e.meanPlantedHeight)} / ${pct(b.meanPlantedHeight)} | `
      + `${fix(100 * e.maxDepthBelowFloor_m)} / ${fix(100 * b.maxDepthBelowFloor_m)} | `
      + `${fix(e.slidePerSecond, 4)} / ${fix(b.slidePerSecond, 4)} / ${fix(e.sourceSlidePerSecond, 4)} | `
      + `${e.legFreeFrames > 0 ? `${fix(e.legDriftMeanDegrees)} / ${fix(e.legDriftMaxDegrees, 1)}, ${e.legFreeFrames}` : 'none'} |`);
  }
  rows.push('');
  rows.push(`Planted feet closer to the floor than the baseline's in **${heightWins} of ${compared}** runs `
    + `with planted frames, sliding less in **${slideWins} of ${compared}**; the largest mean leg drift `
    + `on leg-free frames is ${fix(worstDrift)} degrees.`);
  return rows.join('\n');
}

function plots(doc, target) {
  return doc.runs.filter((r) => r.svg && stem(r.target) === target)
    .map((r) => `![${stem(r.motion)} → ${target}](${path.relative(outDir, r.svg)})`).join('\n');
}

function benchSection() {
  if (!bench) return 'Benchmarks were not run.';
  const by = {};
  for (const b of bench.benchmarks) by[b.name] = b;
  const ns = (b) => b.cpu_time * { ns: 1, us: 1e3, ms: 1e6, s: 1e9 }[b.time_unit || 'ns'];
  const rows = ['| benchmark | CPU time | items/s |', '|---|---|---|'];
  for (const b of bench.benchmarks) {
    if (b.run_type === 'aggregate') continue;
    const t = ns(b);
    const time = t > 1e6 ? `${(t / 1e6).toFixed(3)} ms` : t > 1e3 ? `${(t / 1e3).toFixed(2)} µs`
      : `${t.toFixed(0)} ns`;
    const items = b.items_per_second ? b.items_per_second.toExponential(3) : '';
    rows.push(`| ${b.name} | ${time} | ${items} |`);
  }
  const lines = [rows.join('\n'), ''];
  const ego = by.BM_RetargetEgocentric, base = by.BM_RetargetBaseline;
  if (ego && base)
    lines.push(`Per frame, same run: egocentric ${(ns(ego) / 1e3).toFixed(1)} µs, baseline `
      + `${(ns(base) / 1e3).toFixed(2)} µs: the egocentric mode costs **${(ns(ego) / ns(base)).toFixed(1)}×** `
      + 'the baseline.');
  const kernel = [34, 100, 300, 1000].map((n) => by[`BM_EgocentricElementKernel/${n}`]).filter(Boolean);
  if (kernel.length) {
    lines.push('', 'Scaling with the number of trunk triangles N (BM_EgocentricElementKernel, 8 joints × N):', '',
      '| N | CPU time / frame | per joint × triangle |', '|---|---|---|');
    for (const b of kernel) {
      const n = Number(b.name.split('/')[1]);
      lines.push(`| ${n} | ${(ns(b) / 1e3).toFixed(2)} µs | ${(ns(b) / (8 * n)).toFixed(1)} ns |`);
    }
    const bigO = bench.benchmarks.find((b) => b.name === 'BM_EgocentricElementKernel_BigO');
    const rms = bench.benchmarks.find((b) => b.name === 'BM_EgocentricElementKernel_RMS');
    if (bigO) lines.push('', `Google Benchmark's fit: ${bigO.cpu_coefficient.toFixed(1)} × N ns `
      + `(${bigO.big_o})${rms ? `, RMS ${(100 * rms.rms).toFixed(0)} %` : ''}: the cost per element is flat, `
      + 'so the stage is linear in N.');
  }
  const crowd = [1, 10, 50, 200].map((n) => by[`BM_RetargetCrowd/${n}`]).filter(Boolean);
  if (crowd.length) {
    lines.push('', 'Scaling with the number of characters N (BM_RetargetCrowd, bench/many_bench.cc: N '
      + 'retargeters, 4 shipped motions × child and alien, each retargets one frame, one thread):', '',
      '| N | CPU time / frame | per character |', '|---|---|---|');
    for (const b of crowd) {
      const n = Number(b.name.split('/')[1]);
      const t = ns(b);
      lines.push(`| ${n} | ${t > 1e6 ? `${(t / 1e6).toFixed(2)} ms` : `${(t / 1e3).toFixed(1)} µs`} | `
        + `${(t / n / 1e3).toFixed(1)} µs |`);
    }
  }
  const many = by['BM_RetargetManySpeedup/real_time'];
  if (many)
    lines.push('', `RetargetMany on 2 threads against 1 (BM_RetargetManySpeedup, 8 clips, wall time `
      + `of both back to back in each iteration): **${many.speedup.toFixed(2)}×** `
      + `(${many.serial_ms.toFixed(1)} ms → ${many.two_threads_ms.toFixed(1)} ms). A wall-time ratio: on `
      + 'this shared machine it moves with the other load from run to run (docs/scaling.md lists the '
      + 'runs); only an idle machine gives the real figure.');
  const clipE = by.BM_ClipThroughputEgocentric, clipB = by.BM_ClipThroughputBaseline;
  if (clipE && clipB)
    lines.push('', `Clip throughput (RetargetClip, hands_on_belly performer → child): egocentric `
      + `${clipE.items_per_second.toFixed(0)} frames/s, baseline ${clipB.items_per_second.toFixed(0)} `
      + 'frames/s of CPU time.');
  return lines.join('\n');
}

function wasmSection() {
  const rows = [];
  const native = bench && bench.benchmarks.find((b) => b.name === 'BM_RetargetEgocentric');
  const nativeMs = native ? native.cpu_time * { ns: 1e-6, us: 1e-3, ms: 1, s: 1e3 }[native.time_unit || 'ns']
    : 0;
  for (const [label, doc] of [['Node', wasmNode], ['Chromium (headless)', wasmBrowser]]) {
    if (!doc) { rows.push(`- ${label}: not run (no WASM build or no browser).`); continue; }
    rows.push(`${label}, mode ${doc.mode}, ${doc.frames} frames:`, '',
      '| characters | ms / frame | ms / character / frame | WASM memory (MiB) | JS heap (MiB) |',
      '|---|---|---|---|---|');
    for (const r of doc.results)
      rows.push(`| ${r.characters} | ${r.msPerFrame.toFixed(3)} | ${r.msPerCharacterFrame.toFixed(4)} `
        + `| ${r.wasmMemoryMiB !== undefined ? r.wasmMemoryMiB.toFixed(1) : '–'} `
        + `| ${r.jsHeapMiB !== undefined ? r.jsHeapMiB.toFixed(1) : '–'} |`);
    const last = doc.results[doc.results.length - 1];
    if (nativeMs > 0 && last)
      rows.push('', `At ${last.characters} characters one retarget costs `
        + `${last.msPerCharacterFrame.toFixed(3)} ms: ${(last.msPerCharacterFrame / nativeMs).toFixed(1)}× `
        + `the native BM_RetargetEgocentric (${nativeMs.toFixed(3)} ms, same script run).`);
    rows.push('');
  }
  return rows.join('\n');
}

const threejsNote = shipped && shipped.runs.length ? '' : '';
const md = `# egomap results: contacts kept, against the baseline and three.js

Generated by \`scripts/results\` (${new Date().toISOString().slice(0, 10)}, ${option('seconds')} s, commit
${commit}).
Do not edit by hand: rerun the script.

## Machine

${lscpuField('Model name')}, ${lscpuField('CPU\\(s\\)')} CPUs (${lscpuField('Core\\(s\\) per socket')} cores per socket,
${lscpuField('Thread\\(s\\) per core')} thread per core), shared with other work while measured: times are
CPU time (Google Benchmark's \`cpu_time\`, \`std::clock\` in \`egomap eval\`, \`process.cpuUsage\` for
three.js), not wall time, and ratios are taken between methods of the same run.

## How to rerun

\`\`\`
scripts/bootstrap        # once: Debian packages and npm ci (three 0.170.0)
scripts/build-wasm       # optional: the WASM benchmarks in Node and Chromium need it
scripts/results          # rebuilds build/results (Release), regenerates this file and docs/results/
\`\`\`

One pair by hand: \`egomap eval --motion assets/motions/hands_on_belly.glb --target
assets/characters/child.glb --json out.json --csv-dir out --svg-dir out\` (\`--source S\` retargets
motions of another file on S's joint names; \`--max-frames N\` subsamples; \`--no-threejs\`).

## Contacts on the skin: the body sweep (\`egomap sweep\`)

${sweep ? sweepSection(sweep) : 'not run'}

## What is measured

Three methods on the same inputs, measured by the same code (\`FrameEvaluator\` in
core/include/egomap/metrics.h and \`ClipMetricsAccumulator\` in core/include/egomap/clip_metrics.h):

- **egocentric**: egomap's egocentric mode (METHOD.md pipeline, 2 passes, planes on);
- **baseline**: egomap's baseline mode (canonical rotation transfer, hips scaled by height);
- **threejs**: three.js 0.170.0 \`SkeletonUtils.retargetClip\` run in Node by
  \`tools/threejs_retarget.mjs\`, with the bone-name map from egomap's humanoid mapping of both
  characters, \`hip\` = the source hips and \`scale\` = the ratio of hip heights above the lowest
  joint (target at rest, source on the clip's first frame; the usual setup); no per-bone
  \`localOffsets\`: retargetClip copies world rotations, so it is exact only when both rigs have
  the same rest orientations (our generated glbs do: there it equals the baseline), and off by the
  rest-pose difference otherwise (the BVH mocap; worst on the iClone CMU files, whose rest pose is
  degenerate).

Metrics (METHOD.md section 8), lengths in heights (% H) of the character they are measured on:

- **contact error**: for each egocentric joint (elbows, hands, knees, feet) whose source distance to
  its nearest body-surface element is under 9 % of the source height, |target gap to the same
  element / target height − source gap / source height|, the gap being the joint's distance minus
  its limb radius (the limb's surface, docs/choices.md "Contact error"); mean over joint-frames in
  contact;
- **penetration**: depth of forearm/shank capsules (and the outer half of upper arms/thighs) into
  the trunk/head mesh and between capsules of different limbs, minus the source's scaled depth;
- **order violations**: source spatial-order planes (48) denormalised on the target with the
  target segment wholly behind;
- **fidelity**: angle between the method's joint local rotations and the baseline's over the 17
  required bones, on frames where the source has no contact (mean and max, degrees);
- **max jump**: the largest frame-to-frame displacement of any required joint (popping);
- **planted-foot height**: where the source foot is planted (within 2 % H of its rest height and
  slower than 0.15 H/s), |target foot height − its rest height|; **foot slide**: its horizontal
  motion between consecutive planted frames.

Real mocap longer than ${option('max-frames') || 240} frames is subsampled to at most that many frames (one
frame in k, the same duration at a lower frame rate) to keep the run short; the egocentric
retargeter's only temporal state is the foot planting's, which takes the lower rate's time step,
so this changes the jump and slide per frame and, slightly, which frames are planted.

## Shipped motions onto shipped characters

${shipped ? summary(shipped) : 'not run'}

${shipped ? perRun(shipped) : ''}

Contact error over time, onto the child (all plots: docs/results/):

${shipped ? plots(shipped, 'child') : ''}

## Real mocap (../shared/data/motions) onto shipped characters

The contact clips (rltonoli boca, entender; CMU 02_10 wash self, 05_03 and 05_04 folding arms) and
CMU 01_01 as a no-contact control (see /work/shared/data/SOURCES.md).

${mocap ? summary(mocap) : 'not run: ../shared/data/motions absent'}

${mocap ? perRun(mocap) : ''}

${mocap ? 'Contact error over time, onto the child:\n\n' + plots(mocap, 'child') : ''}

## Feet and legs (docs/evaluation.md "Feet and legs")

Planted = the foot planting's own source detection (a heel or toe within 1.5 % H of the source
floor and slower than 0.05 H/s, released above 2.5 % H or 0.1 H/s); height = the lowest skinned
foot vertex above the target's floor (the heel and toe points when the target has no skin);
slide = the planted heel and toe points' horizontal motion per second; leg drift = the six leg
bones' world rotations against the baseline's, on frames where no source knee or ankle is within
3 % H of an element.

Shipped motions onto shipped characters:

${feetSection(shipped)}

Real mocap onto shipped characters:

${feetSection(mocap)}

Real mocap onto the real rigs of ../shared/data/characters:

${feetSection(rigs)}

## Benchmarks (Google Benchmark, CPU time)

${benchSection()}

The trunk mesh size is the compile-time constant \`kTrunkTriangleCount\`, so the scaling benchmark
(bench/scaling_bench.cc) runs the per-element work of the egocentric coordinates and their
denormalisation (closest point, Appendix A importances, displacement and orientation in the
element frame, path scale, denormalised candidate, importance-weighted blend) over synthetic
arrays of 34, 100, 300 and 1000 triangles with the library's public geometry functions;
\`BM_ComputeEgocentricCoordinatesShipped\` is the real stage on the shipped mesh.

## WASM (bench/wasm_bench.mjs, bench/wasm_bench_browser.mjs)

Each character has its own Retargeter; every frame each samples the source clip and retargets.
Wall time (performance.now) in a single-threaded loop, memory after the run.

${wasmSection()}
`;
fs.writeFileSync(out, md.replace(/\n{3,}/g, '\n\n'));
