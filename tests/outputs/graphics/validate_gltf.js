// Validate one .glb with the Khronos glTF-Validator and print its report as JSON.
// Usage: node validate_gltf.js VALIDATOR_PACKAGE_DIR FILE.glb
"use strict";
const fs = require("fs");
const validator = require(process.argv[2]);
const bytes = new Uint8Array(fs.readFileSync(process.argv[3]));
validator
  .validateBytes(bytes, { maxIssues: 0 })
  .then((report) => process.stdout.write(JSON.stringify(report)))
  .catch((error) => {
    process.stderr.write(String(error) + "\n");
    process.exit(2);
  });
