/**
 * Makes docs/screenshot.png (1280×800) for the README: starts `serve --replay` on the bundled
 * recording, opens the page in headless Chromium, waits until the head is moving and the plots
 * are full, and saves the page. Then the VR view (/vr.html, 1280×720) in each mode:
 * docs/vr-mono.png, docs/vr-stereo.png, docs/vr-lens.png. Usage: npx tsx scripts/screenshot.ts [out.png]
 */
import { join } from 'node:path';
import { launchChromium } from '../test/web/chromium.js';
import { REPO, replayDump, startBridgeProcess } from '../test/web/bridge-process.js';

/**
 * Replay position (s into the bundled dump) that shows a turned head: the dump starts about 3 s
 * before the motion, so this is about 35 s into it, with 10 s of motion on the plots.
 */
const SHOW_AT_S = 38;
const SPEED = 10;

async function main(): Promise<void> {
  const out = process.argv[2] ?? join(REPO, 'docs', 'screenshot.png');
  const bridge = await startBridgeProcess(await replayDump(), 0, ['--speed', String(SPEED), '--loop']);
  const browser = await launchChromium({ width: 1280, height: 800 });
  try {
    const { page } = browser;
    await page.goto(bridge.url);
    const deadline = Date.now() + 120_000;
    // Fast-forward to the moving part, then back to 1× so the plots show ~10 s of real motion.
    for (;;) {
      const pos = (await page.evaluate('window.__imu && window.__imu.status && window.__imu.status.replay ? window.__imu.status.replay.positionS : 0')) as number;
      if (pos >= SHOW_AT_S - 10) break;
      if (Date.now() > deadline) throw new Error(`replay did not reach ${SHOW_AT_S - 10} s`);
      await page.waitForTimeout(200);
    }
    await page.selectOption('#replay-speed', '1');
    await page.check('#compare-checks input[value="madgwick"]');
    await page.waitForTimeout(10_000);
    await page.screenshot({ path: out });
    if (browser.errors.length) throw new Error(`page errors:\n${browser.errors.join('\n')}`);
    console.log(`wrote ${out}`);
    await page.setViewportSize({ width: 1280, height: 720 });
    for (const mode of ['mono', 'stereo', 'lens']) {
      await page.goto(`${bridge.url}vr.html?mode=${mode}`);
      const drawBy = Date.now() + 120_000;
      for (;;) {
        const frames = (await page.evaluate('window.__vr && window.__vr.view.appliedMessage ? window.__vr.view.frames : 0')) as number;
        if (frames > 5) break;
        if (Date.now() > drawBy) throw new Error(`VR view (${mode}) did not draw: ${String(await page.evaluate('JSON.stringify({ frames: window.__vr && window.__vr.view.frames, orientations: window.__vr && window.__vr.orientations, connected: window.__vr && window.__vr.connected })'))} ${browser.errors.join('; ')}`);
        await page.waitForTimeout(200);
      }
      // The figures stay in the corner; the settings panel is folded.
      if (await page.isVisible('#vr-panel details[open]')) await page.click('#vr-panel summary');
      await page.waitForTimeout(1500);
      const file = join(REPO, 'docs', `vr-${mode}.png`);
      await page.screenshot({ path: file });
      console.log(`wrote ${file}`);
    }
    if (browser.errors.length) throw new Error(`VR view errors:\n${browser.errors.join('\n')}`);
  } finally {
    await browser.close();
    await bridge.stop();
  }
}

main().catch((err: unknown) => {
  console.error(err instanceof Error ? err.message : err);
  process.exitCode = 1;
});
