/**
 * `mkdir -p` that fails fast. Node 20's `mkdirSync(path, { recursive: true })` never returns for
 * a path under a pseudo-filesystem such as /proc (it retries the parent forever at 100 % CPU, and
 * the process no longer answers signals), so folders named by the user are made one level at a
 * time from the nearest existing ancestor.
 */
import { mkdirSync, statSync } from 'node:fs';
import { dirname, resolve } from 'node:path';

/** Makes folder `path` and its missing parents; throws the OS error (ENOENT, EACCES, ENOTDIR, …) at the first level that cannot be made. */
export function makeDirectory(path: string): void {
  const missing: string[] = [];
  let p = resolve(path);
  for (;;) {
    let isDir: boolean | undefined;
    try {
      isDir = statSync(p).isDirectory();
    } catch (err) {
      if ((err as NodeJS.ErrnoException).code !== 'ENOENT') throw err;
    }
    if (isDir === true) break;
    if (isDir === false) {
      throw Object.assign(new Error(`ENOTDIR: not a directory, mkdir '${p}'`), { code: 'ENOTDIR', path: p });
    }
    missing.push(p);
    const parent = dirname(p);
    if (parent === p) break;
    p = parent;
  }
  for (let i = missing.length - 1; i >= 0; i--) {
    try {
      mkdirSync(missing[i]);
    } catch (err) {
      // Made by someone else in between: fine.
      if ((err as NodeJS.ErrnoException).code !== 'EEXIST') throw err;
    }
  }
}
