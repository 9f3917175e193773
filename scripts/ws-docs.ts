/** Writes the generated parts of docs/websocket.md and docs/websocket.schema.json (`npm run docs:ws`). */
import { readFileSync, writeFileSync } from 'node:fs';
import { withGeneratedSection, wsJsonSchema } from '../server/src/contract/ws-docs.js';

const md = 'docs/websocket.md';
writeFileSync(md, withGeneratedSection(readFileSync(md, 'utf8')));
writeFileSync('docs/websocket.schema.json', `${JSON.stringify(wsJsonSchema(), null, 2)}\n`);
console.log(`wrote ${md} and docs/websocket.schema.json`);
