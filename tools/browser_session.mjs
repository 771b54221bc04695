// One headless browser session for the browser tests and benches: web/serve.mjs on a free port
// (port 0, the port read back from its first line) and Debian's Chromium in a fresh persistent
// profile, driven by playwright-core. `close()` undoes both and removes the profile.
//   const session = await openBrowserSession({ wasmDir, chromiumArgs: ['--use-angle=swiftshader'] });
//   const page = await session.context.newPage(); await page.goto(`${session.baseUrl}web/...`);
//   await session.close();
// CHROMIUM selects the browser binary (default /usr/bin/chromium).
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

export const repoRoot = resolve(dirname(fileURLToPath(import.meta.url)), '..');

// Every session runs Chromium headless, unsandboxed (the CI runs as root) and without a GPU.
const BASE_ARGS = ['--headless', '--no-sandbox', '--disable-gpu'];

// Starts web/serve.mjs on port 0; resolves with { server, baseUrl } once it prints its address,
// rejects when it exits first or says nothing for 20 s. `wasmDir`: the build it serves under
// /wasm/ (the server's default when omitted).
export function startServer({ wasmDir } = {}) {
  const args = [join(repoRoot, 'web', 'serve.mjs'), '--port', '0'];
  if (wasmDir) args.push('--wasm-dir', wasmDir);
  const server = spawn(process.execPath, args, { stdio: ['ignore', 'pipe', 'inherit'] });
  return new Promise((resolveStart, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error(`server did not start: ${out}`)), 20000);
    server.stdout.on('data', (chunk) => {
      out += chunk;
      const m = out.match(/http:\/\/127\.0\.0\.1:(\d+)\//);
      if (m) {
        clearTimeout(timer);
        resolveStart({ server, baseUrl: `http://127.0.0.1:${m[1]}/` });
      }
    });
    server.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`server exited with ${code}: ${out}`));
    });
  });
}

// Chromium with BASE_ARGS plus `chromiumArgs`, in a new profile under the temp folder named
// after `profilePrefix`. Resolves with { context, profile }.
export async function launchChromium({ profilePrefix = 'egomap-chromium-', chromiumArgs = [],
  viewport } = {}) {
  const profile = mkdtempSync(join(tmpdir(), profilePrefix));
  try {
    const context = await chromium.launchPersistentContext(profile, {
      executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
      headless: true,
      ...(viewport ? { viewport } : {}),
      args: [...BASE_ARGS, ...chromiumArgs],
    });
    return { context, profile };
  } catch (error) {
    rmSync(profile, { recursive: true, force: true });
    throw error;
  }
}

// The server and the browser together; options as startServer's and launchChromium's.
// Resolves with { baseUrl, context, server, close }.
export async function openBrowserSession(options = {}) {
  const { server, baseUrl } = await startServer(options);
  let launched;
  try {
    launched = await launchChromium(options);
  } catch (error) {
    server.kill();
    throw error;
  }
  const { context, profile } = launched;
  let closed = false;
  const close = async () => {
    if (closed) return;
    closed = true;
    try {
      await context.close();
    } finally {
      server.kill();
      rmSync(profile, { recursive: true, force: true });
    }
  };
  return { baseUrl, context, server, close };
}
