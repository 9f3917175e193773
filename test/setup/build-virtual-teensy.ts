/**
 * Vitest global setup: builds the virtual Teensy (`make -C firmware virtual`) once before the tests,
 * so a test that starts it spends its time limit on the board, not on g++ (a build from clean
 * takes a minute on a loaded 2-core machine). A no-op when it is up to date.
 */
import { buildVirtualTeensy } from '../../server/src/sources/virtual-teensy.js';

export default function setup(): void {
  buildVirtualTeensy();
}
