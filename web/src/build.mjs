// npm run build: bundles the page (main.js) and the fit worker with esbuild into dist/,
// beside index.html and the core's .wasm from pkg/ (built by `make web/pkg`).
import { build } from "esbuild";
import { copyFile, mkdir, rm, stat } from "node:fs/promises";
import { dirname, join } from "node:path";
import process from "node:process";
import { fileURLToPath } from "node:url";

const web = join(dirname(fileURLToPath(import.meta.url)), "..");
const dist = join(web, "dist");
const wasm = join(web, "pkg", "cpgmotion_wasm_bg.wasm");

try {
  await stat(join(web, "pkg", "cpgmotion_wasm.js"));
  await stat(wasm);
} catch {
  console.error(
    `error: the wasm core is not built (${join(web, "pkg")} has no cpgmotion_wasm.js or .wasm): run \`make web/pkg\``,
  );
  process.exit(2);
}

await rm(dist, { recursive: true, force: true });
await mkdir(dist, { recursive: true });
await build({
  entryPoints: { main: join(web, "src", "main.js"), fitworker: join(web, "src", "fitworker.js") },
  outdir: dist,
  bundle: true,
  format: "esm",
  target: "es2022",
  minify: true,
  sourcemap: "linked",
  legalComments: "linked",
  logLevel: "warning",
});
await copyFile(join(web, "index.html"), join(dist, "index.html"));
await copyFile(wasm, join(dist, "cpgmotion_wasm_bg.wasm"));
console.log(`wrote ${dist}: index.html, main.js, fitworker.js, cpgmotion_wasm_bg.wasm`);
