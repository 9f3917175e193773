/** Types for clock-offset.js (plain JS served to the page; this lets the Node tests type-check). */
export class ClockOffset {
  constructor(sameClock: boolean, windowMs?: number);
  readonly sameClock: boolean;
  note(nowMs: number, tHostMs: number): void;
  readonly offsetMs: number;
}
export function isLoopbackName(hostname: string): boolean;
