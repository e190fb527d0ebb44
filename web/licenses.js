// Writes src/moviola/serve/static/THIRD-PARTY-LICENSES.txt: the license of every npm package
// bundled into editor.js (the non-dev packages of package-lock.json), as MIT asks.
const fs = require("fs");
const path = require("path");

const lock = JSON.parse(fs.readFileSync(path.join(__dirname, "package-lock.json"), "utf8"));
const out = ["Third-party software bundled into editor.js (built by web/build.sh).", ""];
for (const [where, info] of Object.entries(lock.packages).sort()) {
  if (!where || info.dev) continue;
  const folder = path.join(__dirname, where);
  const file = fs.readdirSync(folder).find((f) => /^licen[cs]e/i.test(f));
  out.push("=".repeat(78), `${where.replace(/^node_modules\//, "")} ${info.version} ` +
    `(${info.license})`, "=".repeat(78));
  out.push(file ? fs.readFileSync(path.join(folder, file), "utf8").trim() : "(no license file)", "");
}
fs.writeFileSync(path.join(__dirname, "../src/moviola/serve/static/THIRD-PARTY-LICENSES.txt"),
  out.join("\n"));
