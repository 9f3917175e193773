/** The replay controls the page may use, found on a source that offers them. */
import type { ByteSource } from '../sources/byte-source.js';
import { ReplaySource, type ReplayPosition } from '../sources/replay-source.js';

/** `status.replay` of docs/websocket.md. */
export type ReplayState = ReplayPosition;

/** A replay source's controls. */
export interface ReplayControl {
  pause(): void;
  resume(): void;
  /** 0.1..10; throws `IMU_ERR_BAD_OPTION` otherwise. */
  setSpeed(speed: number): void;
  replayState(): ReplayState;
}

/** The controls of `source` when it is a replay, else null. */
export function asReplayControl(source: ByteSource): ReplayControl | null {
  if (!(source instanceof ReplaySource)) return null;
  return {
    pause: () => source.pause(),
    resume: () => source.resume(),
    setSpeed: (x) => source.setSpeed(x),
    replayState: () => source.position(),
  };
}
