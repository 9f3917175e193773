/** Wire protocol v1 (docs/protocol.md) and the course text stream: re-exports only. */
export * from './crc16.js';
export * from './cobs.js';
export * from './frames.js';
export * from './frame-encoder.js';
export * from './frame-decoder.js';
export * from './unit-converter.js';
export * from './text-stream-parser.js';
export * from './stream-detector.js';
export * from './dump-reader.js';
