/**
 * Time as a dependency. Code that waits or paces (pacer, replay, synthetic device, serial
 * watchdog and backoff) takes a Clock instead of reading `performance.now()` and the global
 * timers, so tests drive it with a fake clock and assert exact schedules.
 */
import { performance } from 'node:perf_hooks';

/** An opaque timer handle of one clock (pass it back to the same clock's clear functions). */
export type TimerHandle = { readonly __timerHandle: unique symbol };

/** Monotonic time and timers. */
export interface Clock {
  /** Monotonic time, ms (arbitrary origin). */
  now(): number;
  /** Calls `fn` once after `ms` milliseconds. */
  setTimeout(fn: () => void, ms: number): TimerHandle;
  clearTimeout(handle: TimerHandle): void;
  /** Calls `fn` every `ms` milliseconds until cleared. */
  setInterval(fn: () => void, ms: number): TimerHandle;
  clearInterval(handle: TimerHandle): void;
}

/** The process's clock: `performance.now()` and Node's timers. */
export const systemClock: Clock = Object.freeze({
  now: () => performance.now(),
  setTimeout: (fn: () => void, ms: number) => setTimeout(fn, ms) as unknown as TimerHandle,
  clearTimeout: (h: TimerHandle) => clearTimeout(h as unknown as NodeJS.Timeout),
  setInterval: (fn: () => void, ms: number) => setInterval(fn, ms) as unknown as TimerHandle,
  clearInterval: (h: TimerHandle) => clearInterval(h as unknown as NodeJS.Timeout),
});
