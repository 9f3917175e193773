/** Clock offset between the bridge and a page on another machine, for the pose-age figure of the VR view. */

/**
 * Estimates the offset between the bridge's clock (`tHostMs`, its Date.now()) and the page's,
 * for a page on another machine (a phone): the smallest (receive time − tHostMs) seen over the
 * last two windows. That is the clock offset plus the quickest one-way transit, so ages measured
 * with it leave out that transit (a few ms on a local network). A page on the bridge's own
 * machine shares its clock and uses offset 0.
 */
export class ClockOffset {
  /**
   * @param {boolean} sameClock true when the page runs on the bridge's machine
   * @param {number} [windowMs] length of one window, ms
   */
  constructor(sameClock, windowMs = 5000) {
    this.sameClock = sameClock;
    this.windowMs = windowMs;
    this.current = Infinity;
    this.previous = Infinity;
    this.windowStart = -Infinity;
  }

  /**
   * Notes one message received at page time `nowMs` (epoch ms) stamped `tHostMs` by the bridge.
   * @param {number} nowMs
   * @param {number} tHostMs
   */
  note(nowMs, tHostMs) {
    if (this.sameClock || !Number.isFinite(tHostMs)) return;
    if (nowMs - this.windowStart >= this.windowMs) {
      this.previous = this.current;
      this.current = Infinity;
      this.windowStart = nowMs;
    }
    const d = nowMs - tHostMs;
    if (d < this.current) this.current = d;
  }

  /** Page clock minus bridge clock, ms (0 on the same machine; NaN before the first message). */
  get offsetMs() {
    if (this.sameClock) return 0;
    const m = Math.min(this.current, this.previous);
    return Number.isFinite(m) ? m : NaN;
  }
}

/**
 * True for the names of this machine's loopback interface: a page opened as one of them runs on
 * the bridge's machine and shares its clock.
 * @param {string} hostname `location.hostname`
 * @returns {boolean}
 */
export function isLoopbackName(hostname) {
  return hostname === 'localhost' || hostname === '[::1]' || hostname === '::1' || /^127\.\d+\.\d+\.\d+$/.test(hostname);
}
