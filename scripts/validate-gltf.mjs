#!/usr/bin/env node
// Validate glTF / GLB files with the Khronos glTF-Validator (npm gltf-validator)
// and print one line per file: `FILE: errors E, warnings W, infos I, hints H`,
// then each error and warning. Exit status 1 if any file has an error or a
// warning, 2 if a file cannot be read or validated.
//
//   node scripts/validate-gltf.mjs model.glb [more.glb ...]

import { readFile } from 'node:fs/promises';
import { createRequire } from 'node:module';

// The validator is Dart compiled to JS; under Node 20 it may look for the
// browser's FileReader. It only needs readAsArrayBuffer on a Blob.
if (typeof globalThis.FileReader === 'undefined') {
  globalThis.FileReader = class {
    readAsArrayBuffer(blob) {
      blob.arrayBuffer().then(
        (buffer) => {
          this.result = buffer;
          this.onload?.({ target: this });
          this.onloadend?.({ target: this });
        },
        (error) => {
          this.error = error;
          this.onerror?.({ target: this });
        },
      );
    }
  };
}

const require = createRequire(import.meta.url);
const validator = require('gltf-validator');

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: node scripts/validate-gltf.mjs FILE.glb [...]');
  process.exit(2);
}
let status = 0;
for (const file of files) {
  let report;
  try {
    const bytes = new Uint8Array(await readFile(file));
    report = await validator.validateBytes(bytes, { uri: file, maxIssues: 100 });
  } catch (e) {
    console.log(`${file}: cannot validate: ${e}`);
    status = 2;
    continue;
  }
  const i = report.issues;
  const info = report.info ?? {};
  console.log(
    `${file}: errors ${i.numErrors}, warnings ${i.numWarnings}, infos ${i.numInfos}, hints ${i.numHints}` +
      ` (${info.totalVertexCount} vertices, ${info.totalTriangleCount} triangles,` +
      ` skins ${info.hasSkins}, max influences ${info.maxInfluences}, UV sets ${info.maxUVs})`,
  );
  for (const m of i.messages) {
    if (m.severity <= 1) {
      console.log(`  ${m.severity === 0 ? 'error' : 'warning'} ${m.code} at ${m.pointer ?? ''}: ${m.message}`);
    }
  }
  if ((i.numErrors > 0 || i.numWarnings > 0) && status === 0) status = 1;
}
process.exit(status);
