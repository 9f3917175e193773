import { defineConfig } from 'vitest/config';

export default defineConfig({
  test: {
    include: ['test/**/*.test.ts'],
    // bin/imu-bridge.js runs dist/: rebuild it first when a source changed. The virtual Teensy is
    // built once here rather than inside the time limit of the first test that starts it.
    globalSetup: ['test/setup/build-dist.ts', 'test/setup/build-virtual-teensy.ts'],
    testTimeout: 30_000,
    hookTimeout: 60_000,
    // Browser, pty and real-time tests are CPU-heavy: beside each other on 2 cores the page tests
    // stalled (a different one each full run), so files run one at a time (~8 min).
    maxWorkers: 1,
  },
});
