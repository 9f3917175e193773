#!/usr/bin/env node
// Launcher: runs the compiled CLI in dist/ (`npm install` builds it through the `prepare` script).
let cli;
try {
  cli = await import('../dist/cli/main.js');
} catch (err) {
  if (err?.code === 'ERR_MODULE_NOT_FOUND' && String(err.message).includes('dist')) {
    console.error('imu-bridge: dist/ is not built; run `npm install` (or `npm run build`) in the package folder');
    process.exit(1);
  }
  throw err;
}
await cli.main();
