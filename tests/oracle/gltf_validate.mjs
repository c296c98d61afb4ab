// Runs the Khronos glTF validator (npm gltf-validator, installed by scripts/install-npm.sh into
// .cache/npm) on each file given and prints one JSON line per file: {"file", "errors", "warnings",
// "infos", "messages": [...]}. Exit status 0 when every file has no errors and no warnings, 1 when
// one has, 77 when the validator is not installed (ctest treats 77 as a skip).
import { createRequire } from 'node:module';
import { readFile } from 'node:fs/promises';
import path from 'node:path';

const [modules, ...files] = process.argv.slice(2);
let validator;
try {
  validator = createRequire(path.resolve(modules, 'noop.js'))('gltf-validator');
} catch (e) {
  console.log(`gltf-validator is not installed under ${modules}: skipping (run scripts/install-npm.sh)`);
  process.exit(77);
}
let failed = false;
for (const file of files) {
  const bytes = new Uint8Array(await readFile(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    externalResourceFunction: (uri) => readFile(path.join(path.dirname(file), decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
  });
  const issues = report.issues;
  const messages = issues.messages.filter((m) => m.severity <= 1).map((m) => `${m.code} ${m.pointer ?? ''}: ${m.message}`);
  console.log(JSON.stringify({ file, errors: issues.numErrors, warnings: issues.numWarnings, infos: issues.numInfos, messages }));
  if (issues.numErrors > 0 || issues.numWarnings > 0) failed = true;
}
process.exit(failed ? 1 : 0);
