/**
 * Public API of `imu-headtrack` (docs/api.md): re-exports only. Conventions: SI units (rad/s,
 * m/s², µT, s), quaternions `[w, x, y, z]` sensor-to-earth with earth ENU (docs/architecture.md).
 */
// Fusing a source in a Node program.
export { openTracker, Tracker, type TrackerOptions, type OrientationEvent, type TrackerEvents } from './api/tracker.js';
// Byte sources.
export type { ByteSource, SourceKind, SourceState, SourceStatus } from './sources/byte-source.js';
export { SerialSource, type SerialSourceOptions } from './sources/serial-source.js';
export { ReplaySource, type ReplaySourceOptions } from './sources/replay-source.js';
export { SyntheticSource, type SyntheticSourceOptions } from './sources/synthetic-source.js';
export { listPorts, findTeensy, formatPortTable, TEENSY_VENDOR_ID, TEENSY_PRODUCT_ID } from './sources/port-finder.js';
export type { PortInfo } from './sources/port-info.js';
// Wire protocol and units.
export { FrameDecoderCore, type DecoderCounters } from './protocol/frame-decoder.js';
export { UnitConverter } from './protocol/unit-converter.js';
export { readDumpSamples, iterateDumpSamples } from './protocol/dump-reader.js';
export type { ImuSample } from './sample.js';
// Fusion.
export { createFilter, listFilters, DEFAULT_FILTER_NAME, type FilterInfo } from './fusion/filter-registry.js';
export type { OrientationFilter, FilterFlags } from './fusion/orientation-filter.js';
export { VqfFilter, DEFAULT_VQF_PARAMS, type VqfParams } from './fusion/vqf-filter.js';
export { predictOrientation } from './fusion/predictor.js';
export { quatMultiply, quatConjugate, quatNormalize, quatRotate, quatToEulerZYX, quatFromEulerZYX, quatAngleBetween, type Quat } from './math/quat.js';
export type { Vec3 } from './math/vec3.js';
// The bridge and its outputs.
export { Pipeline, type PipelineOptions } from './pipeline/pipeline.js';
export type { OrientationOutput, OrientationUpdate } from './pipeline/orientation-output.js';
export { startBridge, type Bridge, type BridgeOptions } from './server/bridge.js';
export { OpentrackSender, type OpentrackSenderOptions } from './outputs/opentrack-sender.js';
export { opentrackAngles } from './outputs/opentrack-pose.js';
export { SlimeVrSender, type SlimeVrSenderOptions } from './outputs/slimevr-sender.js';
// Errors.
export { ImuError, type ImuErrorCode } from './errors.js';
