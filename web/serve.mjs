// A tiny static server for the demo page (no network beyond the loopback address it listens on).
// Serves, from the repository root, only what the page needs:
//   /                      -> web/index.html
//   /web/...               the page's modules (web/crowd/: many characters, one thread or workers)
//   /wasm/...              build/wasm/dist (egomap.js + the wasm module)
//   /node_modules/three/..., /node_modules/lil-gui/...
//   /assets/...            shipped characters and motions
//   /manifest.json         the shipped characters and motions, listed from assets/
// Usage: node web/serve.mjs [--port N] [--host 127.0.0.1] [--wasm-dir build/wasm/dist]
//                           [--assets assets]   (PORT, EGOMAP_WASM_DIST, EGOMAP_ASSETS too)
import { createServer } from 'node:http';
import { readFile, readdir, stat } from 'node:fs/promises';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(fileURLToPath(new URL('..', import.meta.url)));
const args = process.argv.slice(2);
const option = (name, fallback) => {
  const i = args.indexOf(`--${name}`);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : fallback;
};
const port = Number(option('port', process.env.PORT ?? 8080));  // 0 = any free port
const host = option('host', '127.0.0.1');
const wasmDir = resolve(root, option('wasm-dir', process.env.EGOMAP_WASM_DIST || 'build/wasm/dist'));
// Another assets folder (same layout: characters/, motions/) for local experiments.
const assetsDir = resolve(root, option('assets', process.env.EGOMAP_ASSETS || 'assets'));

const MIME = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json; charset=utf-8',
  '.wasm': 'application/wasm',
  '.glb': 'model/gltf-binary',
  '.gltf': 'model/gltf+json',
  '.vrm': 'model/gltf-binary',
  '.vrma': 'model/gltf-binary',
  '.bvh': 'text/plain; charset=utf-8',
  '.png': 'image/png',
  '.svg': 'image/svg+xml',
  '.md': 'text/plain; charset=utf-8',
  '.ts': 'text/plain; charset=utf-8',
};

// URL prefix -> folder on disk.
const MOUNTS = [
  ['/web/', join(root, 'web')],
  ['/packages/egomap/src/', join(root, 'packages', 'egomap', 'src')],
  ['/wasm/', wasmDir],
  ['/node_modules/three/', join(root, 'node_modules', 'three')],
  ['/node_modules/lil-gui/', join(root, 'node_modules', 'lil-gui')],
  // three-vrm and three-vrm-animation: the browser test loads the page's VRM / VRMA downloads.
  ['/node_modules/@pixiv/', join(root, 'node_modules', '@pixiv')],
  ['/assets/', assetsDir],
];

async function listAssets(folder, extensions) {
  try {
    const names = await readdir(join(assetsDir, folder));
    return names.filter((n) => extensions.includes(extname(n).toLowerCase())).sort()
      // "clapping" for clapping.glb, "clapping.bvh" for its BVH twin: names stay unique.
      .map((n) => ({ name: n.replace(/\.glb$/i, ''), url: `/assets/${folder}/${n}` }));
  } catch {
    return [];
  }
}

async function manifest() {
  return {
    characters: await listAssets('characters', ['.glb', '.vrm']),
    motions: await listAssets('motions', ['.glb', '.bvh']),
  };
}

// Cross-origin isolation (COOP + COEP): SharedArrayBuffer, which the Web Worker crowd
// (web/crowd/workers.html) shares its poses through, exists only on an isolated page. Everything
// is served from this one origin, so require-corp blocks nothing the pages load.
const ISOLATION = {
  'Cross-Origin-Opener-Policy': 'same-origin',
  'Cross-Origin-Embedder-Policy': 'require-corp',
};

function send(res, status, type, body) {
  res.writeHead(status, { 'Content-Type': type, 'Cache-Control': 'no-store', ...ISOLATION });
  res.end(body);
}

const server = createServer(async (req, res) => {
  try {
    const url = new URL(req.url, 'http://localhost');
    let path = decodeURIComponent(url.pathname);
    if (path === '/' || path === '/index.html') path = '/web/index.html';
    if (path === '/favicon.ico') return send(res, 204, 'text/plain', '');
    if (path === '/manifest.json') {
      return send(res, 200, MIME['.json'], JSON.stringify(await manifest()));
    }
    for (const [prefix, folder] of MOUNTS) {
      if (!path.startsWith(prefix)) continue;
      const file = normalize(join(folder, path.slice(prefix.length)));
      if (file !== folder && !file.startsWith(folder + sep)) break;  // no ../ escapes
      const info = await stat(file).catch(() => null);
      if (!info || !info.isFile()) break;
      const type = MIME[extname(file).toLowerCase()] || 'application/octet-stream';
      return send(res, 200, type, await readFile(file));
    }
    send(res, 404, 'text/plain; charset=utf-8', `not found: ${path}\n`);
  } catch (error) {
    send(res, 500, 'text/plain; charset=utf-8', `server error: ${error.message}\n`);
  }
});

server.listen(port, host, () => {
  console.log(`egomap demo on http://${host}:${server.address().port}/ (Ctrl-C stops)`);
});
for (const signal of ['SIGINT', 'SIGTERM']) process.on(signal, () => server.close(() => process.exit(0)));
