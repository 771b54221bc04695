// Many characters in headless Chromium (playwright-core): web/crowd/index.html with 200
// characters on one thread (SIMD build, then the plain build), and web/crowd/workers.html with the
// 200 spread over Web Workers. Reports the frame rate the retargeting allows (a timed loop of
// crowd frames), the frames requestAnimationFrame delivered with the crowd in each, and the worker
// crowd's frame rate. For the one-thread pages also the renderer main thread's CPU time per crowd
// frame (DevTools ThreadTime around window.crowdLoop), which on a shared machine says what an
// idle core would reach. Usage: node bench/crowd_browser.mjs [--n 200] [--frames N]
//   (EGOMAP_WASM_DIST, CHROMIUM as for the other benches). Prints one JSON line per page.
import { resolve } from 'node:path';
import { openBrowserSession, repoRoot as root } from '../tools/browser_session.mjs';

const args = process.argv.slice(2);
const option = (name, fallback) => {
  const i = args.indexOf(`--${name}`);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : fallback;
};
const n = Number(option('n', 200));
const frames = Number(option('frames', 240));
const dist = resolve(root, process.env.EGOMAP_WASM_DIST || 'build/wasm/dist');
const session = await openBrowserSession({ wasmDir: dist,
  profilePrefix: 'egomap-crowd-bench-' });
const { baseUrl, context } = session;
try {
  for (const path of [`index.html?n=${n}&frames=${frames}&simd=true&keep=1`,
    `index.html?n=${n}&frames=${frames}&simd=false&keep=1`,
    `workers.html?n=${n}&frames=${frames}&simd=true`]) {
    const page = await context.newPage();
    await page.goto(`${baseUrl}web/crowd/${path}`);
    await page.waitForFunction(() => window.result, null, { timeout: 600_000 });
    const result = await page.evaluate(() => window.result);
    if (path.startsWith('index.html') && !result.error) {
      const cdp = await context.newCDPSession(page);
      await cdp.send('Performance.enable');
      const threadTime = async () => (await cdp.send('Performance.getMetrics')).metrics
        .find((m) => m.name === 'ThreadTime').value;
      const t0 = await threadTime();
      await page.evaluate((count) => window.crowdLoop(count), frames);
      result.cpuMsPerFrame = (1e3 * ((await threadTime()) - t0)) / frames;
      result.cpuFps = 1000 / result.cpuMsPerFrame;
    }
    console.log(JSON.stringify({ page: path, ...result }));
    await page.close();
  }
} finally {
  await session.close();
}
