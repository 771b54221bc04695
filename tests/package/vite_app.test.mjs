// The packed npm tarball in a fresh Vite app (scripts/test.d/60-package.sh; needs the npm
// registry for vite and three): installs it in a temporary folder, builds web/example/main.js
// with `vite build`, serves the output on 127.0.0.1 and runs it in Debian's headless Chromium,
// checking that the bundler copied the .wasm and that the app retargets frames (window.result).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { copyFileSync, existsSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync,
  writeFileSync } from 'node:fs';
import { createServer } from 'node:http';
import { tmpdir } from 'node:os';
import { dirname, extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const repoRoot = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
const version = /project\(egomap VERSION ([0-9.]+)/.exec(
  readFileSync(join(repoRoot, 'CMakeLists.txt'), 'utf8'))[1];
const tarball = resolve(process.env.EGOMAP_NPM_TARBALL ||
  join(repoRoot, 'build/npm', `egomap-${version}.tgz`));
const viteVersion = process.env.EGOMAP_VITE_VERSION || '7';

const MIME = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm',
  '.glb': 'model/gltf-binary', '.css': 'text/css' };

function serve(folder) {
  const server = createServer((request, response) => {
    let path = decodeURIComponent(new URL(request.url, 'http://x').pathname);
    if (path.endsWith('/')) path += 'index.html';
    const file = normalize(join(folder, path));
    if (!file.startsWith(folder + sep) || !existsSync(file)) {
      response.writeHead(404).end();
      return;
    }
    response.writeHead(200, { 'content-type': MIME[extname(file)] || 'application/octet-stream' });
    response.end(readFileSync(file));
  });
  return new Promise((ok) => server.listen(0, '127.0.0.1', () => ok(server)));
}

test('packed tarball in a Vite app retargets in Chromium', { timeout: 600_000 }, async () => {
  assert.ok(existsSync(tarball), `no ${tarball} (run scripts/build-npm)`);
  const app = mkdtempSync(join(tmpdir(), 'egomap-vite-'));
  const profile = mkdtempSync(join(tmpdir(), 'egomap-chromium-'));
  let server = null;
  let browser = null;
  try {
    writeFileSync(join(app, 'package.json'), JSON.stringify({ name: 'egomap-vite-app',
      private: true, type: 'module' }, null, 2));
    const three = JSON.parse(readFileSync(join(repoRoot, 'node_modules/three/package.json'),
      'utf8')).version;
    const threeMinor = three.split('.').slice(0, 2).join('.');
    execFileSync('npm', ['install', '--no-audit', '--no-fund', '--loglevel=error',
      `vite@${viteVersion}`, `three@${three}`, 'typescript@5', `@types/three@~${threeMinor}`,
      tarball], { cwd: app, stdio: 'inherit' });
    // The shipped .d.ts files: a typed use of both entries compiles with strict TypeScript.
    writeFileSync(join(app, 'check.ts'), `import * as THREE from 'three';
import { createEgomap, version, type Egomap, type Retargeter } from 'egomap';
import { ThreeRetargeter, vrmHumanoidMapping, type VrmLike } from 'egomap/three';
export async function check(source: THREE.Object3D, vrm: VrmLike, clip: THREE.AnimationClip) {
  const egomap: Egomap = await createEgomap({ wasmUrl: '/egomap.wasm' });
  const retargeter = new ThreeRetargeter(egomap, source, vrm, { mode: 'baseline' });
  retargeter.update();
  const out: THREE.AnimationClip = retargeter.retargetClip(clip, { fps: 60 });
  const raw: Retargeter = retargeter.retargeter;
  const rotations: Float32Array = raw.targetLocalRotations;
  const mapping: Record<string, string> = vrmHumanoidMapping(vrm);
  const error: number | null = retargeter.contactMetrics().meanContactError;
  retargeter.dispose();
  return [version, out.name, rotations.length, mapping.hips, error];
}
`);
    execFileSync(join(app, 'node_modules/.bin/tsc'), ['--noEmit', '--strict', '--target',
      'es2022', '--module', 'esnext', '--moduleResolution', 'bundler', '--skipLibCheck', 'false',
      'check.ts'], { cwd: app, stdio: 'inherit' });
    // The example app as a Vite project: its main.js, an index.html, the assets it loads.
    copyFileSync(join(repoRoot, 'web/example/main.js'), join(app, 'main.js'));
    writeFileSync(join(app, 'index.html'), `<!doctype html><html><head><meta charset="utf-8">
<script>window.EGOMAP_ASSETS = new URL('./assets/', location.href).href;</script></head>
<body><div id="status"></div><script type="module" src="./main.js"></script></body></html>\n`);
    for (const file of ['characters/performer.glb', 'characters/child.glb',
      'motions/clapping.glb']) {
      mkdirSync(dirname(join(app, 'public/assets', file)), { recursive: true });
      copyFileSync(join(repoRoot, 'assets', file), join(app, 'public/assets', file));
    }
    execFileSync(join(app, 'node_modules/.bin/vite'), ['build', '--base', './', '--logLevel',
      'warn'], { cwd: app, stdio: 'inherit' });
    const built = readdirSync(join(app, 'dist/assets'));
    assert.ok(built.some((f) => f.endsWith('.wasm')), `no .wasm in dist/assets: ${built}`);

    server = await serve(join(app, 'dist'));
    const url = `http://127.0.0.1:${server.address().port}/`;
    // A fresh profile folder (playwright's form of --user-data-dir).
    browser = await chromium.launchPersistentContext(profile, { executablePath: '/usr/bin/chromium',
      headless: true, args: ['--headless', '--no-sandbox', '--disable-gpu',
        '--disable-background-networking', '--disable-component-update', '--disable-sync'] });
    const page = await browser.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.goto(url);
    await page.waitForFunction(() => window.result && (window.result.error ||
      window.result.frames >= 30), null, { timeout: 120_000 });
    const result = await page.evaluate(() => window.result);
    assert.equal(result.error, undefined, `app error: ${result.error}`);
    assert.equal(result.version, version);
    // Chromium runs WebAssembly SIMD: the entry picked the SIMD128 build, and the bundle has both.
    assert.equal(result.simd, true);
    assert.ok(built.filter((f) => f.endsWith('.wasm')).length >= 2, `${built}`);
    assert.ok(result.frames >= 30);
    // The child is 1.2 m tall (assets/README.md); its retargeted hand is somewhere on its body.
    assert.ok(Math.abs(result.height - 1.2) < 0.01, `height ${result.height}`);
    assert.ok(result.handWorld.every(Number.isFinite), `${result.handWorld}`);
    assert.ok(result.handWorld[1] > 0.2 && result.handWorld[1] < 1.3, `${result.handWorld}`);
    assert.deepEqual(errors, []);
  } finally {
    if (browser) await browser.close();
    if (server) server.close();
    rmSync(app, { recursive: true, force: true });
    rmSync(profile, { recursive: true, force: true });
  }
});
