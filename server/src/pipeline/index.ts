/** The bridge's data path: re-exports only. */
export * from './pipeline.js';
export * from './device-session.js';
export * from './filter-bank.js';
export * from './calibration-stage.js';
export * from './text-stream-view.js';
export * from './recorder.js';
export * from './dump-writer.js';
export * from './plot-decimator.js';
export * from './rate-meter.js';
export * from './log-throttle.js';
export * from './replay-control.js';
export * from './status-message.js';
