#!/usr/bin/env node
// Launcher: runs the TypeScript CLI through tsx, so `npx imu-bridge` and `npm start` need no build.
import { register } from 'tsx/esm/api';

register();
const { main } = await import('../server/src/cli/main.ts');
await main();
