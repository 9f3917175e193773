import { describe, it, expect } from 'vitest';
import { readFileSync } from 'node:fs';
import { Kind, type TSchema } from '@sinclair/typebox';
import { withGeneratedSection, wsJsonSchema } from '../../server/src/contract/ws-docs.js';
import { COMMANDS, SERVER_MESSAGES } from '../../server/src/contract/ws-messages.js';

/** Every object property below `s` without a description, as paths. */
function undocumented(s: TSchema, path: string): string[] {
  const o = s as TSchema & Record<string, unknown>;
  const out: string[] = [];
  if (o[Kind] === 'Object') {
    for (const [k, p] of Object.entries((o.properties ?? {}) as Record<string, TSchema>)) {
      if (k !== 'type' && k !== 'ok' && typeof p.description !== 'string') out.push(`${path}.${k}`);
      out.push(...undocumented(p, `${path}.${k}`));
    }
  }
  for (const key of ['anyOf', 'items']) {
    const v = o[key];
    if (Array.isArray(v)) v.forEach((x: TSchema) => out.push(...undocumented(x, path)));
    else if (v && typeof v === 'object') out.push(...undocumented(v as TSchema, `${path}[]`));
  }
  return out;
}

describe('docs/websocket.md and the schema', () => {
  it('the reference section is what the schema renders (run `npm run docs:ws` after changing the schema)', () => {
    const doc = readFileSync('docs/websocket.md', 'utf8');
    expect(doc).toBe(withGeneratedSection(doc));
  });

  it('docs/websocket.schema.json is the schema', () => {
    expect(JSON.parse(readFileSync('docs/websocket.schema.json', 'utf8'))).toEqual(JSON.parse(JSON.stringify(wsJsonSchema())));
  });

  it('every field of every message and command argument has a description', () => {
    const missing = [
      ...Object.entries(SERVER_MESSAGES).flatMap(([k, s]) => undocumented(s, k)),
      ...Object.entries(COMMANDS).flatMap(([k, c]) => undocumented(c.args, `${k}.args`)),
    ];
    expect(missing).toEqual([]);
  });

  it('names no protocol-1 snake_case field or command outside the changelog', () => {
    const doc = readFileSync('docs/websocket.md', 'utf8');
    const before = doc.slice(0, doc.indexOf('## Changelog'));
    expect(before.match(/`[a-z]+_[a-z_]+`/g) ?? []).toEqual([]);
  });
});
