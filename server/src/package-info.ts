/** The installed package: its name, version (package.json is the one place it is written) and files. */
import { createRequire } from 'node:module';
import { dirname, join } from 'node:path';
import { ImuError } from './errors.js';

const require = createRequire(import.meta.url);

// Self-reference by name (package.json `exports` lists ./package.json), so this resolves the same
// from server/src (tests), dist/ (installed) and a copy in another project's node_modules.
const manifestPath = require.resolve('imu-headtrack/package.json');
const manifest = require(manifestPath) as { version: string };

/** The package's folder (holds package.json, web/, data/replay/). */
export const PACKAGE_ROOT = dirname(manifestPath);

/** Package version, from package.json. */
export const PACKAGE_VERSION: string = manifest.version;

/** Absolute path of a file shipped with the package, e.g. `packagePath('web')`. */
export function packagePath(...segments: string[]): string {
  return join(PACKAGE_ROOT, ...segments);
}

/** The folder of an installed dependency, found by module resolution (works wherever npm put it). */
export function dependencyDir(name: string): string {
  let dir = dirname(require.resolve(name));
  // Walk up from the entry file to the folder whose package.json names the package.
  for (;;) {
    try {
      const pkg = require(join(dir, 'package.json')) as { name?: string };
      if (pkg.name === name) return dir;
    } catch {
      // no package.json here: keep walking up
    }
    const parent = dirname(dir);
    if (parent === dir) throw new ImuError('IMU_ERR_FILE', `cannot locate the folder of package '${name}'`, { name });
    dir = parent;
  }
}
