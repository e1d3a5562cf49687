// Validate a glTF file with the Khronos glTF Validator (npm package gltf-validator) and print
// its report as JSON. Usage: node validate_gltf.mjs NODE_MODULES_FOLDER FILE.glb
import { readFile } from 'node:fs/promises';
import { createRequire } from 'node:module';
import path from 'node:path';

const [modules, file] = process.argv.slice(2);
const require = createRequire(path.join(path.resolve(modules), 'index.js'));
const validator = require('gltf-validator');
const data = new Uint8Array(await readFile(file));
const report = await validator.validateBytes(data, { maxIssues: 0 });
console.log(JSON.stringify(report));
