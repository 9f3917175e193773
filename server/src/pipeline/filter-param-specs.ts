/**
 * Ranges and units of the filters' numeric params for the page's inputs (`hello.filters[].params`
 * as `{ value, min, max, unit }`). Units and lower bounds are those documented on each filter's
 * Params; `max` is the top of a sensible input range only (the filters check lower bounds, not
 * upper ones). Params missing here (a new filter, a new param) are sent as bare values.
 */
import type { ParamSpec as WireParamSpec } from '../contract/ws-messages.js';

/** Range and unit of one numeric param. */
export interface ParamRange {
  min: number;
  max: number;
  /** Unit as on the page ('' for unitless). */
  unit: string;
}


const s = (min: number, max: number): ParamRange => ({ min, max, unit: 's' });
const dps = (min: number, max: number): ParamRange => ({ min, max, unit: '°/s' });
const none = (min: number, max: number): ParamRange => ({ min, max, unit: '' });

/** Per filter name, per param. */
export const FILTER_PARAM_RANGES: Readonly<Record<string, Readonly<Record<string, ParamRange>>>> = Object.freeze({
  vqf: {
    tauAcc: s(0, 30),
    tauMag: s(0, 60),
    biasSigmaInit: dps(0, 5),
    biasForgettingTime: s(0, 1000),
    biasClip: dps(0, 10),
    biasSigmaMotion: dps(0, 1),
    biasSigmaMotion6D: dps(0, 1),
    biasVerticalForgettingFactor: none(0, 1),
    biasSigmaRest: dps(0, 1),
    restMinT: s(0, 10),
    restFilterTau: s(0, 5),
    restThGyr: dps(0, 20),
    restThAcc: { min: 0, max: 5, unit: 'm/s²' },
    magCurrentTau: s(0, 1),
    magRefTau: s(0, 100),
    magNormTh: none(0, 1),
    magDipTh: { min: 0, max: 90, unit: '°' },
    magNewTime: s(0, 100),
    magNewFirstTime: s(0, 60),
    magNewMinGyr: dps(0, 200),
    magMinUndisturbedTime: s(0, 10),
    magMaxRejectionTime: s(0, 300),
    magRejectionFactor: none(1, 10),
    magTrustFullBelow: none(0, 5),
    magTrustMuteAbove: none(0, 10),
    magTrustHeadingSigma: { min: 0, max: 90, unit: '°' },
    magTrustHeadingTau: s(0, 10),
    magTrustRecoveryTime: s(0, 10),
    magTrustUnverifiedGain: none(0, 1),
    magTrustUnverifiedMuteAbove: none(0, 20),
    magHoldTime: s(0, 1),
  },
  madgwick: {
    beta: { min: 0, max: 1, unit: 'rad/s' },
    zeta: { min: 0, max: 0.1, unit: 'rad/s²' },
  },
  mahony: {
    kp: { min: 0, max: 5, unit: 'rad/s' },
    ki: { min: 0, max: 0.1, unit: 'rad/s²' },
  },
  complementary: { tau: s(0, 100) },
  'accel-tilt': { tau: s(0, 10) },
  flatland: { tau: s(0, 10) },
});

/** `params` of filter `name` for `hello`: every number and boolean param as a {@link WireParamSpec}. */
export function describeParams(name: string, params: object, defaults: object): Record<string, WireParamSpec> {
  const ranges = Object.hasOwn(FILTER_PARAM_RANGES, name) ? FILTER_PARAM_RANGES[name] : {};
  const out: Record<string, WireParamSpec> = {};
  const dflt = defaults as Record<string, unknown>;
  for (const [key, value] of Object.entries(params)) {
    const r = Object.hasOwn(ranges, key) ? ranges[key] : undefined;
    if (typeof value === 'number' && r !== undefined) out[key] = { type: 'number', value, default: dflt[key] as number, ...r, label: key, doc: '' };
    else if (typeof value === 'boolean') out[key] = { type: 'boolean', value, default: dflt[key] as boolean, label: key, doc: '' };
  }
  return out;
}
