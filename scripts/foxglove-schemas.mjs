// Writes the Foxglove JSON schemas balancebot's MCAP files use
// (src/balancebot/io/foxglove/NAME.json, compiled into the program) from the
// npm package @foxglove/schemas (web/report/node_modules, pinned in
// web/report/package-lock.json), so that they are the package's, never retyped.
//   node scripts/foxglove-schemas.mjs           rewrite the committed copies
//   node scripts/foxglove-schemas.mjs --check   exit 1 if a copy differs from the package
import { createRequire } from "node:module";
import { readFileSync, writeFileSync, existsSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const root = join(dirname(fileURLToPath(import.meta.url)), "..");
const require = createRequire(join(root, "web/report/package.json"));
const schemas = require("@foxglove/schemas/jsonschema");
const version = require("@foxglove/schemas/package.json").version;
const NAMES = ["PoseInFrame", "FrameTransform", "Log"];  // what the MCAP export writes
const check = process.argv.includes("--check");
let bad = 0;
for (const name of NAMES) {
  if (!schemas[name]) { console.error(`@foxglove/schemas ${version} has no ${name}`); process.exit(1); }
  const text = JSON.stringify(schemas[name], null, 2) + "\n";
  const path = join(root, "src/balancebot/io/foxglove", `${name}.json`);
  if (check) {
    if (!existsSync(path) || readFileSync(path, "utf8") !== text) {
      console.error(`${path} differs from @foxglove/schemas ${version}: run node scripts/foxglove-schemas.mjs`);
      bad++;
    }
  } else {
    writeFileSync(path, text);
    console.log(`wrote ${path} (@foxglove/schemas ${version})`);
  }
}
if (bad) process.exit(1);
if (check) console.log(`${NAMES.length} schemas equal @foxglove/schemas ${version}`);
