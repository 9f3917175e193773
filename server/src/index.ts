/** Public API of the IMU bridge: re-exports only. */
export * from './errors.js';
export type { ImuSample } from './sample.js';
export * from './pipeline/index.js';
export * from './server/index.js';
export { runCli, main } from './cli/main.js';
