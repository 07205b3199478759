#!/usr/bin/env node
// How long `roterr view`'s page takes to load the paper's runs, against a
// baseline page (tests/viewer/baseline.html: the same libraries, one box
// and one plot line) loaded in the same browser: Debian's chromium,
// headless, driven by playwright-core, with software WebGL (SwiftShader).
//
// For each repetition, one freshly started browser loads the page twice
// ("cold": the browser's first page, which also starts its GPU process;
// "warm": a new tab in the running browser, as when a user opens the page),
// then another fresh browser does the same with the baseline. The time is
// the page's own: from navigation start to its first drawn frame
// (window.roterrView.loadMs.firstFrame).
//
// Usage: scripts/viewer_bench.mjs [--roterr EXE] [--reps N] [--doc]
//   --doc rewrites the block between <!-- BEGIN viewer: load --> and
//   <!-- END viewer: load --> in docs/viewer.md.
import { createRequire } from "module";
import { execFileSync } from "child_process";
import fs from "fs";
import os from "os";
import path from "path";
import url from "url";

const root = path.resolve(path.dirname(url.fileURLToPath(import.meta.url)), "..");
const require = createRequire(path.join(root, "tools/viewer/package.json"));
const { chromium } = require("playwright-core");

const args = process.argv.slice(2);
function option(name, fallback) {
  const i = args.indexOf(name);
  return i >= 0 ? args[i + 1] : fallback;
}
const roterr = option("--roterr", path.join(root, "build/release/tools/roterr"));
const reps = Number(option("--reps", "3"));
const doc = args.includes("--doc");
if (!fs.existsSync(roterr)) {
  console.error(`viewer_bench: ${roterr} does not exist; build first (cmake --build --preset release) or pass --roterr EXE`);
  process.exit(2);
}
const chromiumPath = process.env.ROTERR_CHROMIUM || "/usr/bin/chromium";
if (!fs.existsSync(chromiumPath)) {
  console.error(`viewer_bench: no browser at ${chromiumPath}; install Debian's chromium ` +
                `(scripts/install-deps.sh) or set ROTERR_CHROMIUM`);
  process.exit(2);
}
if (!Number.isInteger(reps) || reps < 1) {
  console.error(`viewer_bench: --reps must be a positive integer, got '${option("--reps")}'`);
  process.exit(2);
}

const work = fs.mkdtempSync(path.join(os.tmpdir(), "roterr-viewer-bench-"));
process.on("exit", () => fs.rmSync(work, { recursive: true, force: true }));
execFileSync(roterr, ["-q", "reproduce", "--plant", "rigid_body", "--no-plot", "--out", work, "--view"],
             { stdio: ["ignore", "ignore", "inherit"] });
const viewDir = path.join(work, "view");
const baseDir = path.join(work, "baseline");
fs.mkdirSync(baseDir);
for (const f of ["three.min.js", "uPlot.iife.min.js", "uPlot.min.css", "viewer.css"])
  fs.copyFileSync(path.join(viewDir, f), path.join(baseDir, f));
fs.copyFileSync(path.join(root, "tests/viewer/baseline.html"), path.join(baseDir, "index.html"));
const runs = JSON.parse(fs.readFileSync(path.join(work, "run.json"), "utf8")).runs.length;
const folderBytes = fs.readdirSync(viewDir).reduce((a, f) => a + fs.statSync(path.join(viewDir, f)).size, 0);
const dataBytes = fs.statSync(path.join(viewDir, "data.js")).size;

async function loadTwice(page_file) {
  const browser = await chromium.launch({
    executablePath: chromiumPath, headless: true,
    args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
  });
  const times = [];
  for (let i = 0; i < 2; i++) {
    const page = await browser.newPage({ viewport: { width: 1400, height: 800 } });
    await page.goto(url.pathToFileURL(page_file).href);
    await page.waitForFunction(() => window.roterrView && window.roterrView.ready, null, { timeout: 60000 });
    times.push(await page.evaluate(() => window.roterrView.loadMs));
    await page.close();
  }
  await browser.close();
  return { cold: times[0], warm: times[1] };
}

const rows = [];
for (let r = 0; r < reps; r++) {
  const view = await loadTwice(path.join(viewDir, "index.html"));
  const base = await loadTwice(path.join(baseDir, "index.html"));
  rows.push({ view, base });
  console.log(`repetition ${r + 1}: view cold ${view.cold.firstFrame.toFixed(0)} ms, warm ` +
              `${view.warm.firstFrame.toFixed(0)} ms (scripts ${view.warm.scripts.toFixed(0)}, built ` +
              `${view.warm.built.toFixed(0)}); baseline cold ${base.cold.firstFrame.toFixed(0)} ms, warm ` +
              `${base.warm.firstFrame.toFixed(0)} ms`);
}

const median = (xs) => { const s = [...xs].sort((a, b) => a - b); return s[(s.length - 1) >> 1]; };
const fmt = (xs) => `${median(xs).toFixed(0)} (${Math.min(...xs).toFixed(0)}-${Math.max(...xs).toFixed(0)})`;
const col = (page, kind, key = "firstFrame") => rows.map((r) => r[page][kind][key]);
const ratios = (kind) => rows.map((r) => r.view[kind].firstFrame / r.base[kind].firstFrame);
const warmMax = Math.max(...col("view", "warm"));
const warmMedian = median(col("view", "warm"));
const baseWarm = col("base", "warm");

function git(...a) {
  try { return execFileSync("git", ["-C", root, ...a], { encoding: "utf8" }).trim(); } catch { return "unknown"; }
}
let cpu = "unknown";
try {
  const m = execFileSync("lscpu", { encoding: "utf8" }).match(/^Model name:\s*(.+)$/m);
  if (m) cpu = m[1].trim();
} catch {}
const chromiumVersion = (() => {
  try { return execFileSync(chromiumPath, ["--version"],
                        { encoding: "utf8", stdio: ["ignore", "pipe", "ignore"] }).trim(); }
  catch { return "chromium"; }
})();

const table = [
  `Measured at commit \`${git("rev-parse", "--short=12", "HEAD")}\`, ${cpu}, ${new Date().toISOString().slice(0, 10)}, ` +
  `${chromiumVersion} headless with software WebGL (SwiftShader), with \`scripts/viewer_bench.mjs --reps ${reps}\`: ` +
  `median (lowest-highest) of ${reps} repetitions, milliseconds from navigation start to the first drawn frame.`,
  "",
  "| page | cold browser [ms] | warm browser [ms] | warm: scripts and data parsed [ms] | warm: scene and plots built [ms] |",
  "|---|---:|---:|---:|---:|",
  `| \`roterr view\` of \`roterr reproduce\` (${runs} runs) | ${fmt(col("view", "cold"))} | ${fmt(col("view", "warm"))} | ` +
  `${fmt(col("view", "warm", "scripts"))} | ${fmt(col("view", "warm", "built"))} |`,
  `| baseline (one box, one plot line) | ${fmt(col("base", "cold"))} | ${fmt(col("base", "warm"))} | ` +
  `${fmt(col("base", "warm", "scripts"))} | ${fmt(col("base", "warm", "built"))} |`,
  "",
  `- The page over the baseline, warm browser: ${ratios("warm").map((x) => x.toFixed(2)).join(" / ")}; ` +
  `cold browser: ${ratios("cold").map((x) => x.toFixed(2)).join(" / ")}.`,
  `- Warm browser, the paper's runs loaded and drawn: median ${warmMedian.toFixed(0)} ms (goal: under 1 s): ` +
  `**${warmMedian < 1000 ? "met" : "not met"} on this machine**; the slowest of the ${reps} loads took ` +
  `${warmMax.toFixed(0)} ms (${warmMax < 1000 ? "also" : "not"} under 1 s). Single loads scatter widely here: ` +
  `the baseline alone took ${Math.min(...baseWarm).toFixed(0)}-${Math.max(...baseWarm).toFixed(0)} ms.`,
  `- The page's folder: ${(folderBytes / 1e6).toFixed(2)} MB, of which data.js ${(dataBytes / 1e6).toFixed(2)} MB.`,
  "",
].join("\n");
console.log("\n" + table);

if (doc) {
  const file = path.join(root, "docs/viewer.md");
  const text = fs.readFileSync(file, "utf8");
  const re = /<!-- BEGIN viewer: load -->\n[\s\S]*?<!-- END viewer: load -->\n/;
  if (!re.test(text)) {
    console.error(`viewer_bench: ${file} has no <!-- BEGIN viewer: load --> ... <!-- END viewer: load --> block`);
    process.exit(2);
  }
  fs.writeFileSync(file, text.replace(re, `<!-- BEGIN viewer: load -->\n${table}<!-- END viewer: load -->\n`));
  console.log(`viewer_bench: wrote ${file}`);
}
