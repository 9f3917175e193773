/**
 * The layering of server/src, checked on the import graph (the TypeScript parser reads every
 * import, export-from and dynamic import(), type-only ones included): each file belongs to a
 * layer, imports only from lower layers or its own folder, and no files import each other in a
 * circle. docs/architecture.md shows the same order.
 */
import { readdirSync, readFileSync } from 'node:fs';
import { dirname, join, relative, resolve } from 'node:path';
import ts from 'typescript';
import { describe, expect, it } from 'vitest';

const ROOT = resolve(import.meta.dirname, '..', '..');
const SRC = join(ROOT, 'server', 'src');

/**
 * The layers, lowest first; names on one rank do not import each other. A top-level file is its
 * own name (errors.ts → `errors`), a folder is its name.
 */
export const LAYERS: readonly (readonly string[])[] = [
  ['errors', 'clock', 'make-dir', 'loopback-host'],
  ['math', 'package-info'],
  ['sample'],
  ['protocol'],
  ['fusion', 'calibration', 'dataset'],
  ['contract'],
  ['sources'],
  ['pipeline'],
  ['outputs', 'doctor'],
  ['api', 'server'],
  ['cli'],
  ['index'],
];

function sourceFiles(): string[] {
  return readdirSync(SRC, { recursive: true, withFileTypes: true })
    .filter((e) => e.isFile() && e.name.endsWith('.ts'))
    .map((e) => relative(SRC, join(e.parentPath, e.name)).split('\\').join('/'))
    .sort();
}

/** Relative module specifiers of a file (static, re-export and dynamic imports). */
function importsOf(file: string): string[] {
  const sf = ts.createSourceFile(file, readFileSync(join(SRC, file), 'utf8'), ts.ScriptTarget.ES2022, true);
  const out: string[] = [];
  const visit = (node: ts.Node): void => {
    if ((ts.isImportDeclaration(node) || ts.isExportDeclaration(node)) && node.moduleSpecifier && ts.isStringLiteral(node.moduleSpecifier)) {
      out.push(node.moduleSpecifier.text);
    } else if (ts.isCallExpression(node) && node.expression.kind === ts.SyntaxKind.ImportKeyword && node.arguments[0] && ts.isStringLiteral(node.arguments[0])) {
      out.push(node.arguments[0].text);
    }
    ts.forEachChild(node, visit);
  };
  visit(sf);
  return out.filter((s) => s.startsWith('.')).map((s) => relative(SRC, resolve(SRC, dirname(file), s)).split('\\').join('/').replace(/\.js$/, '.ts'));
}

const groupOf = (file: string): string => (file.includes('/') ? file.slice(0, file.indexOf('/')) : file.replace(/\.ts$/, ''));
const rankOf = (group: string): number => LAYERS.findIndex((names) => names.includes(group));

describe('layering of server/src', () => {
  const files = sourceFiles();
  const graph = new Map(files.map((f) => [f, importsOf(f)]));

  it('puts every file in a layer and every import in an existing file', () => {
    expect(files.filter((f) => rankOf(groupOf(f)) < 0)).toEqual([]);
    const missing = [...graph].flatMap(([f, deps]) => deps.filter((d) => !graph.has(d)).map((d) => `${f} -> ${d}`));
    expect(missing).toEqual([]);
  });

  it('imports only from lower layers (or the same folder)', () => {
    const upward: string[] = [];
    for (const [file, deps] of graph) {
      for (const dep of deps) {
        const from = groupOf(file);
        const to = groupOf(dep);
        if (from === to) continue;
        if (rankOf(to) < rankOf(from)) continue;
        upward.push(`${file} -> ${dep} (${from} may not import ${to})`);
      }
    }
    expect(upward).toEqual([]);
  });

  it('has no import cycles between files', () => {
    // Tarjan's strongly connected components; any component of more than one file is a cycle.
    let index = 0;
    const idx = new Map<string, number>();
    const low = new Map<string, number>();
    const stack: string[] = [];
    const onStack = new Set<string>();
    const cycles: string[][] = [];
    const connect = (v: string): void => {
      idx.set(v, index);
      low.set(v, index++);
      stack.push(v);
      onStack.add(v);
      for (const w of graph.get(v) ?? []) {
        if (!graph.has(w)) continue;
        if (!idx.has(w)) {
          connect(w);
          low.set(v, Math.min(low.get(v)!, low.get(w)!));
        } else if (onStack.has(w)) low.set(v, Math.min(low.get(v)!, idx.get(w)!));
      }
      if (low.get(v) === idx.get(v)) {
        const scc: string[] = [];
        let w: string;
        do {
          w = stack.pop()!;
          onStack.delete(w);
          scc.push(w);
        } while (w !== v);
        if (scc.length > 1 || (graph.get(v) ?? []).includes(v)) cycles.push(scc.sort());
      }
    };
    for (const f of files) if (!idx.has(f)) connect(f);
    expect(cycles).toEqual([]);
  });

  it('is the order docs/architecture.md shows', () => {
    const doc = readFileSync(join(ROOT, 'docs', 'architecture.md'), 'utf8');
    const line = LAYERS.map((names) => names.join(' · ')).join(' < ');
    expect(doc).toContain(line);
  });
});
