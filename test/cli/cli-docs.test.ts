/**
 * docs/cli.md against the parser: every command (and sub-command) the CLI knows has a `## name`
 * section, every option its parser declares is named in that section, and the synopsis of each
 * section names only options that exist. Reads commander's own option tables, so a flag added to
 * a command without its line in docs/cli.md (or a doc line left for a removed flag) fails here.
 */
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import type { Command } from 'commander';
import { describe, expect, it } from 'vitest';
import { buildProgram } from '../../server/src/cli/main.js';
import { REPO } from '../web/bridge-process.js';
import { bufferIo } from './helpers.js';

const DOC = readFileSync(join(REPO, 'docs', 'cli.md'), 'utf8');

/** The text of `## title` up to the next `## ` heading, or null. */
function section(title: string): string | null {
  const lines = DOC.split('\n');
  const start = lines.findIndex((l) => l === `## ${title}`);
  if (start < 0) return null;
  const end = lines.findIndex((l, i) => i > start && l.startsWith('## '));
  return lines.slice(start + 1, end < 0 ? undefined : end).join('\n');
}

/** `--flag` as a word: not the start of a longer flag (`--course` in `--course-ws`). */
function names(text: string, flag: string): boolean {
  return new RegExp(`(^|[^\\w-])${flag.replace(/[-]/g, '\\-')}(?![\\w-])`).test(text);
}

/** Every command with options of its own or no sub-commands, with its path (`calibrate mag`). */
function leaves(cmd: Command, path: string[] = []): Array<{ path: string; cmd: Command }> {
  if (cmd.commands.length === 0) return [{ path: path.join(' '), cmd }];
  return cmd.commands.filter((c) => c.name() !== 'help').flatMap((c) => leaves(c, [...path, c.name()]));
}

async function allCommands(): Promise<Array<{ path: string; cmd: Command }>> {
  const top = await buildProgram(bufferIo());
  const out: Array<{ path: string; cmd: Command }> = [];
  for (const c of top.commands) {
    // Each command is loaded in full only when named.
    const program = await buildProgram(bufferIo(), [c.name()]);
    const full = program.commands.find((x) => x.name() === c.name());
    if (full === undefined) throw new Error(`command ${c.name()} not built`);
    out.push(...leaves(full, [c.name()]));
  }
  return out;
}

describe('docs/cli.md', () => {
  it('has a section for every command, naming every option of its parser', async () => {
    const commands = await allCommands();
    expect(commands.map((c) => c.path)).toEqual(expect.arrayContaining(['serve', 'record', 'synth', 'fuse', 'eval', 'calibrate mag', 'calibrate accel', 'ports']));
    const missing: string[] = [];
    for (const { path, cmd } of commands) {
      const text = section(path);
      if (text === null) {
        missing.push(`no section "## ${path}"`);
        continue;
      }
      for (const o of cmd.options) {
        const flag = o.long ?? o.short;
        if (flag !== undefined && !names(text, flag)) missing.push(`${path} ${flag}`);
      }
    }
    expect(missing).toEqual([]);
    expect(commands.find((c) => c.path === 'serve')!.cmd.options.map((o) => o.long)).toEqual(expect.arrayContaining(['--course-ws', '--course-dir', '--course-rate', '--course-mode']));
  });

  it('names in each synopsis only options the command has', async () => {
    const stale: string[] = [];
    for (const { path, cmd } of await allCommands()) {
      const synopsis = /```\n([\s\S]*?)```/.exec(section(path) ?? '')?.[1] ?? '';
      const known = new Set(cmd.options.map((o) => o.long));
      for (const m of synopsis.matchAll(/--[a-z][\w-]*/g)) if (!known.has(m[0])) stale.push(`${path} ${m[0]}`);
    }
    expect(stale).toEqual([]);
  });

  it('names the program-wide options', async () => {
    const top = await buildProgram(bufferIo());
    for (const o of top.options) expect(names(DOC, o.long!), o.long).toBe(true);
  });
});
