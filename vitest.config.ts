import { defineConfig } from 'vitest/config';

/**
 * Pure logic tests: no browser, pty, child process, virtual board or real-time wait (a file that
 * gains one moves to `io`). They run first, two at a time in shared workers (no per-file module
 * isolation: none of them patches globals or timers), which saves the per-file start-up that
 * dominated their time. Whole folders where every file is pure, else file by file.
 */
const UNIT = [
  'test/{accuracy,architecture,calibration,dataset,doctor,math,protocol}/**/*.test.ts',
  // vqf-allocation spawns a process that samples its own heap: io.
  'test/fusion/!(vqf-allocation).test.ts',
  'test/{loopback-host,make-dir}.test.ts',
  'test/cli/{course-terminal,terminal-keys,trial-evaluation}.test.ts',
  'test/contract/{parse-command,ws-docs}.test.ts',
  'test/helpers/{course-firmware,head-motion}.test.ts',
  'test/outputs/{course-lines,opentrack-pose}.test.ts',
  'test/pipeline/{calibration-stage,clip-guard,device-link,filter-bank,filter-param-specs,host-timebase,mounting-stage,plot-decimator,rate-meter,recorder-concurrency,recorder}.test.ts',
  'test/reliability/recording-oracle.test.ts',
  'test/server/{http-server,port-picker,qr-code,security-headers,static-files,token-bucket,vr-link}.test.ts',
  'test/sources/{byte-source,dump-schedule,motion-generator,pacer,port-finder,port-finder-platforms,replay-source,synthetic-source,sysfs-usb,teensy-watcher}.test.ts',
  'test/web/{chart-data,clock-offset,frame-mapping,pose-predict,source-guide,viewer-optics}.test.ts',
];

const shared = { testTimeout: 30_000, hookTimeout: 60_000 };

export default defineConfig({
  test: {
    projects: [
      {
        test: { ...shared, name: 'unit', include: UNIT, sequence: { groupOrder: 0 }, maxWorkers: 2, isolate: false },
      },
      {
        test: {
          ...shared,
          name: 'io',
          include: ['test/**/*.test.ts'],
          exclude: UNIT,
          sequence: { groupOrder: 1 },
          // bin/imu-bridge.js runs dist/: rebuild it first when a source changed. The virtual Teensy is
          // built once here rather than inside the time limit of the first test that starts it.
          globalSetup: ['test/setup/build-dist.ts', 'test/setup/build-virtual-teensy.ts'],
          // Browser, pty and real-time tests are CPU-heavy: beside each other on 2 cores the page tests
          // stalled (a different one each full run), so these files run one at a time.
          maxWorkers: 1,
        },
      },
    ],
  },
});
