// The Khronos glTF validator (npm gltf-validator, locked in package-lock.json) over each file named:
//   node scripts/validate_gltf.mjs FILE.glb ...
// prints one JSON line a file: its path, the numbers of errors, warnings, infos and hints, and its first
// messages (code, severity, pointer, message); exits 1 when any file has an error, 2 on bad usage.
import { readFile } from "node:fs/promises";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const validator = require("gltf-validator");
const files = process.argv.slice(2);
if (files.length === 0) {
  console.error("usage: node scripts/validate_gltf.mjs FILE.glb ...");
  process.exit(2);
}
let failed = false;
for (const path of files) {
  const data = new Uint8Array(await readFile(path));
  const report = await validator.validateBytes(data, { maxIssues: 0, format: "glb" });
  const issues = report.issues;
  failed = failed || issues.numErrors > 0;
  console.log(JSON.stringify({
    path, errors: issues.numErrors, warnings: issues.numWarnings, infos: issues.numInfos, hints: issues.numHints,
    messages: issues.messages.slice(0, 20), info: report.info,
  }));
}
process.exit(failed ? 1 : 0);
