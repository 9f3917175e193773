/** One line of the doctor's report: a check, its verdict, the measured figure and what to do. */

/** Verdict of a check: `skip` when it could not be made (not applicable, not measured). */
export type CheckStatus = 'pass' | 'warn' | 'fail' | 'skip';

/** A finished check. */
export interface CheckResult {
  /** Stable id (`port`, `firmware`, `rate`, `gravity-x`, …) for `--json` consumers. */
  id: string;
  /** What was checked, a few words. */
  title: string;
  status: CheckStatus;
  /** The measured figure with its unit, as printed. */
  figure: string;
  /** The measured value(s) in SI units (or as named in `figure`), null when nothing was measured. */
  value: number | number[] | string | null;
  /** What to do about a warn or fail (also a hint on skip). */
  advice?: string;
}

const RANK: Record<CheckStatus, number> = { skip: 0, pass: 1, warn: 2, fail: 3 };

/** The worst verdict of `checks` (`skip` when there are none that count). */
export function worstStatus(checks: readonly CheckResult[]): CheckStatus {
  let worst: CheckStatus = 'skip';
  for (const c of checks) if (RANK[c.status] > RANK[worst]) worst = c.status;
  return worst;
}

/** A check result; `advice` only when given. */
export function result(id: string, title: string, status: CheckStatus, figure: string, value: CheckResult['value'], advice?: string): CheckResult {
  const r: CheckResult = { id, title, status, figure, value };
  if (advice !== undefined && advice !== '') r.advice = advice;
  return r;
}
