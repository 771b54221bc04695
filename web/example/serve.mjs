// A tiny static server for the example app (loopback only): serves from the repository root just
// what web/example/index.html's import map and main.js load: web/example/, the built package
// (packages/egomap/dist, scripts/build-npm), three.js from node_modules, and assets/.
// Usage: node web/example/serve.mjs [--port N]   then open http://127.0.0.1:N/web/example/
import { createServer } from 'node:http';
import { readFile } from 'node:fs/promises';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(fileURLToPath(new URL('../..', import.meta.url)));
const ALLOWED = ['web/example/', 'packages/egomap/dist/', 'node_modules/three/', 'assets/'];
const MIME = { '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8', '.wasm': 'application/wasm',
  '.glb': 'model/gltf-binary', '.json': 'application/json' };

/** Starts the server; resolves to the http.Server (port 0 = any free port). */
export function startExampleServer(port = 0, host = '127.0.0.1') {
  const server = createServer(async (request, response) => {
    let path = decodeURIComponent(new URL(request.url, 'http://x').pathname).replace(/^\/+/, '');
    if (path === '') path = 'web/example/';
    if (path.endsWith('/')) path += 'index.html';
    const file = normalize(join(root, path));
    if (!file.startsWith(root + sep) || !ALLOWED.some((a) => path.startsWith(a))) {
      response.writeHead(404).end('not served');
      return;
    }
    try {
      const body = await readFile(file);
      const type = MIME[extname(file)] || 'application/octet-stream';
      response.writeHead(200, { 'content-type': type });
      response.end(body);
    } catch {
      response.writeHead(404).end('not found');
    }
  });
  return new Promise((ok) => server.listen(port, host, () => ok(server)));
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const i = process.argv.indexOf('--port');
  const server = await startExampleServer(i > 0 ? Number(process.argv[i + 1]) : 8081);
  console.log(`egomap example: http://127.0.0.1:${server.address().port}/web/example/`);
}
