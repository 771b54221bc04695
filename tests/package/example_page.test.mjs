// The example app as shipped (web/example/index.html with its import map, no bundler) against
// the built package (packages/egomap/dist, scripts/build-npm), in headless Chromium: it must
// retarget frames (window.result) with no page error.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { startExampleServer } from '../../web/example/serve.mjs';

test('web/example retargets with the package through its import map', { timeout: 180_000 },
  async () => {
    const profile = mkdtempSync(join(tmpdir(), 'egomap-chromium-'));
    const server = await startExampleServer(0);
    let browser = null;
    try {
      browser = await chromium.launchPersistentContext(profile, {
        executablePath: '/usr/bin/chromium', headless: true,
        args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
          '--disable-component-update', '--disable-sync'] });
      const page = await browser.newPage();
      const errors = [];
      page.on('pageerror', (e) => errors.push(String(e)));
      await page.goto(`http://127.0.0.1:${server.address().port}/web/example/?target=longarms`);
      await page.waitForFunction(() => window.result && (window.result.error ||
        window.result.frames >= 30), null, { timeout: 120_000 });
      const result = await page.evaluate(() => window.result);
      assert.equal(result.error, undefined, `app error: ${result.error}`);
      assert.equal(result.target, 'longarms');
      assert.ok(result.frames >= 30);
      assert.ok(result.handWorld.every(Number.isFinite), `${result.handWorld}`);
      assert.deepEqual(errors, []);
    } finally {
      if (browser) await browser.close();
      server.close();
      rmSync(profile, { recursive: true, force: true });
    }
  });
