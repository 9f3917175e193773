/** HTTP + WebSocket server of the bridge: re-exports only. */
export * from './bridge.js';
export * from './http-server.js';
export * from './static-files.js';
export * from './security-headers.js';
export * from './ws-hub.js';
export * from './command-schema.js';
export * from './token-bucket.js';
export * from './qr-code.js';
export * from './vr-link.js';
