// The crowd pages (web/crowd/) in headless Chromium: the server sends COOP/COEP, so the page is
// cross-origin isolated and has SharedArrayBuffer; the one-thread crowd loads the SIMD build by
// feature detection and retargets; the crowd spread over two Web Workers gives, through shared
// memory, exactly what the same characters give on the page's own thread. No timing is asserted
// (bench/crowd_browser.mjs measures).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { openBrowserSession } from '../../tools/browser_session.mjs';

let session;
let baseUrl;
let context;

before(async () => {
  session = await openBrowserSession({ profilePrefix: 'egomap-crowd-chromium-',
    chromiumArgs: ['--disable-background-networking', '--disable-component-update',
      '--disable-sync'] });
  ({ baseUrl, context } = session);
});

after(async () => {
  if (session) await session.close();
});

async function resultOf(path) {
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  const response = await page.goto(`${baseUrl}${path}`);
  await page.waitForFunction(() => window.result, null, { timeout: 240_000 });
  const result = await page.evaluate(() => window.result);
  const headers = response.headers();
  await page.close();
  assert.deepEqual(errors, []);
  return { result, headers };
}

test('the server sends COOP/COEP and the one-thread crowd runs on the SIMD build', async () => {
  const { result, headers } = await resultOf('web/crowd/index.html?n=12&frames=10');
  assert.equal(headers['cross-origin-opener-policy'], 'same-origin');
  assert.equal(headers['cross-origin-embedder-policy'], 'require-corp');
  assert.equal(result.error, undefined, result.error);
  assert.equal(result.characters, 12);
  assert.equal(result.simd, true);  // Chromium has WebAssembly SIMD: feature detection picks it
  assert.ok(result.finite);
  assert.ok(result.msPerFrame > 0);
});

test('the plain build loads with simd=false', async () => {
  const { result } = await resultOf('web/crowd/index.html?n=6&frames=5&simd=false');
  assert.equal(result.error, undefined, result.error);
  assert.equal(result.simd, false);
});

test('the crowd over two Web Workers shares its poses and matches this thread bit for bit',
  async () => {
    const { result } = await resultOf('web/crowd/workers.html?n=13&workers=2&frames=8');
    assert.equal(result.error, undefined, result.error);
    assert.equal(result.crossOriginIsolated, true);
    assert.equal(result.sharedArrayBuffer, true);
    assert.equal(result.workers, 2);
    assert.equal(result.characters, 13);
    assert.equal(result.maxDifference, 0);
  });
