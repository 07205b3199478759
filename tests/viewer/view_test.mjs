// roterr view in a real headless browser (Debian's chromium driven by
// playwright-core; no browser download): the paper's runs written by
// `roterr reproduce --view` open from file:// with no console error and no
// network request, show one vehicle per run in the figures' colours, put
// each at its CSV position and attitude at t, hide a toggled metric in the
// scene and the plots, and draw a picture that is not blank.
//
// Usage: node view_test.mjs ROTERR_EXE WORK_DIR SCREENSHOT_PNG
import { createRequire } from "module";
import { execFileSync, spawnSync } from "child_process";
import fs from "fs";
import path from "path";
import url from "url";

const here = path.dirname(url.fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, "../../tools/viewer/package.json"));
const { chromium } = require("playwright-core");

const [roterr, work, screenshotPath] = process.argv.slice(2);
let failures = 0;
function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures++;
}

fs.rmSync(work, { recursive: true, force: true });
execFileSync(roterr, ["-q", "reproduce", "--plant", "rigid_body", "--no-plot", "--out", work, "--view"],
             { stdio: "inherit" });
const page_file = path.join(work, "view", "index.html");
const runJson = JSON.parse(fs.readFileSync(path.join(work, "run.json"), "utf8"));

function readCsv(file) {
  const lines = fs.readFileSync(path.join(work, file), "utf8").trim().split("\n");
  const header = lines[0].split(",");
  return { header, rows: lines.slice(1).map((l) => l.split(",").map(Number)) };
}

// The figures' colours (tools/metric_style.py; tests/tools/plot_figures_test.py
// checks that these are the same).
const COLORS = { A: "#d62728", B: "#1f77b4", C: "#2ca02c", D: "#8c564b", E: "#ff7f0e",
                 F: "#9467bd", G: "#17becf", ZYX: "#7f7f7f", px4: "#2f4f4f",
                 mellinger: "#b8860b", brescianini: "#9acd32", lee: "#ff1493" };

const browser = await chromium.launch({
  executablePath: process.env.ROTERR_CHROMIUM || "/usr/bin/chromium",
  headless: true,
  args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
});
const page = await browser.newPage({ viewport: { width: 1400, height: 800 } });
const errors = [], requests = [];
page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
page.on("pageerror", (e) => errors.push(String(e)));
page.on("request", (r) => { if (!r.url().startsWith("file://")) requests.push(r.url()); });

// The page is ready once its first frame is drawn. Its load time is
// measured by scripts/viewer_bench.mjs, not here; this only waits (a hang
// guard).
await page.goto(url.pathToFileURL(page_file).href);
await page.waitForFunction(() => window.roterrView && window.roterrView.ready, null, { timeout: 60000 });
const inPage = await page.evaluate(() => window.roterrView.loadMs);
console.log(`page loaded with ${runJson.runs.length} runs: first frame ${inPage.firstFrame.toFixed(0)} ms ` +
            `after navigation start in a just-started browser (scripts and data parsed at ` +
            `${inPage.scripts.toFixed(0)} ms, built at ${inPage.built.toFixed(0)} ms)`);
check(inPage.scripts <= inPage.built && inPage.built <= inPage.firstFrame,
      "load times in order: scripts parsed, scene and plots built, first frame");

const experiments = await page.evaluate(() => window.roterrView.experiments());
check(experiments.length === 3, `three experiments (${experiments})`);
for (const exp of experiments) {
  await page.evaluate((e) => window.roterrView.selectExperiment(e), exp);
  await page.evaluate(() => window.roterrView.setTime(1.0));
  const vehicles = await page.evaluate(() => window.roterrView.vehicles());
  const runs = runJson.runs.filter((r) => r.experiment === exp);
  check(vehicles.length === runs.length, `${exp}: ${vehicles.length} vehicles for ${runs.length} runs`);
  for (const v of vehicles) {
    if (COLORS[v.label]) check(v.meshColor === COLORS[v.label] && v.color === COLORS[v.label],
                               `${exp} ${v.label}: colour ${v.meshColor}`);
    // The CSV's sample at t = 1 s: position and quaternion (sign free).
    const csv = readCsv(v.file);
    const ti = csv.header.indexOf("time_s"), xi = csv.header.indexOf("x_m"), wi = csv.header.indexOf("qw");
    const row = csv.rows.find((r) => Math.abs(r[ti] - 1.0) < 1e-9);
    const dp = Math.hypot(v.position[0] - row[xi], v.position[1] - row[xi + 1], v.position[2] - row[xi + 2]);
    const q = [row[wi], row[wi + 1], row[wi + 2], row[wi + 3]];
    const dot = Math.abs(q.reduce((a, c, k) => a + c * v.quaternion[k], 0) / Math.hypot(...q));
    check(dp < 1e-3 && dot > 1 - 1e-6, `${exp} ${v.label}: at t = 1 s within ${dp.toExponential(1)} m ` +
          `of its CSV position, attitude |q.q_csv| = ${dot.toFixed(9)}`);
  }
}

// The goal marker of each experiment, from run.json's set-point reference.
const GOALS = { exp1_direction_change: [0, 3, 0], exp2_yaw_step: [0, 3, 0], exp3_diagonal: [3, 3, 0] };
for (const exp of experiments) {
  await page.evaluate((e) => window.roterrView.selectExperiment(e), exp);
  const goals = await page.evaluate(() => window.roterrView.goals());
  check(goals.length === 1 && goals[0].every((c, k) => Math.abs(c - GOALS[exp][k]) < 1e-9),
        `${exp}: one goal marker at ${JSON.stringify(goals[0])}`);
}

// Toggling a metric hides it in the scene and the plots.
await page.evaluate(() => window.roterrView.selectExperiment("exp2_yaw_step"));
await page.evaluate(() => window.roterrView.toggle("B", false));
let vs = await page.evaluate(() => window.roterrView.vehicles());
let plots = await page.evaluate(() => window.roterrView.plots());
check(vs.find((v) => v.label === "B").visible === false && vs.find((v) => v.label === "E").visible,
      "toggling B off hides its vehicle and keeps E");
check(plots.length >= 5 && plots.every((p) => p.shown.find((s) => s.label === "B").show === false),
      `toggling B off hides it in all ${plots.length} plots`);
await page.evaluate(() => window.roterrView.toggle("B", true));
vs = await page.evaluate(() => window.roterrView.vehicles());
check(vs.find((v) => v.label === "B").visible, "toggling B on shows it again");

// A picture at t = 1 s that is not blank: pixel statistics of the scene.
await page.evaluate(() => { window.roterrView.setTime(1.0); });
await page.waitForTimeout(300);
// Each shown run is drawn in its own colour too: the scene has pixels of
// it (its trail and body), not just a material that says so. One read of
// the scene's pixels serves both checks.
const shownColours = (await page.evaluate(() => window.roterrView.vehicles()))
  .filter((v) => v.visible).map((v) => v.color);
const stats = await page.evaluate((shown) => {
  const c = document.querySelector("#scene canvas");
  const tmp = document.createElement("canvas");
  tmp.width = c.width; tmp.height = c.height;
  const g = tmp.getContext("2d");
  g.drawImage(c, 0, 0);
  const d = g.getImageData(0, 0, tmp.width, tmp.height).data;
  let nonWhite = 0;
  const colours = new Set();
  for (let i = 0; i < d.length; i += 4 * 7) {
    if (d[i] < 240 || d[i + 1] < 240 || d[i + 2] < 240) nonWhite++;
    colours.add((d[i] >> 4) * 256 + (d[i + 1] >> 4) * 16 + (d[i + 2] >> 4));
  }
  const rgb = shown.map((h) => [1, 3, 5].map((k) => parseInt(h.slice(k, k + 2), 16)));
  const counts = rgb.map(() => 0);
  for (let i = 0; i < d.length; i += 4)
    rgb.forEach((q, j) => {
      if (Math.abs(d[i] - q[0]) <= 6 && Math.abs(d[i + 1] - q[1]) <= 6 && Math.abs(d[i + 2] - q[2]) <= 6) counts[j]++;
    });
  return { fraction: nonWhite / (d.length / 4 / 7), colours: colours.size, counts };
}, shownColours);
check(stats.fraction > 0.01 && stats.colours > 20,
      `the scene is drawn: ${(100 * stats.fraction).toFixed(1)} % non-white pixels, ${stats.colours} colours`);
check(shownColours.length > 0 && stats.counts.every((n) => n >= 20),
      `every shown run is drawn in its colour: ${shownColours.map((c, j) => `${c} ${stats.counts[j]} px`).join(", ")}`);
// The plots are drawn too (their canvases are CPU-backed): each has lines
// in colour (axes and labels are grey), in several of the metrics' hues.
const plotStats = await page.evaluate(() => [...document.querySelectorAll("#plots canvas")].map((c) => {
  const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
  let coloured = 0;
  const hues = new Set();
  for (let i = 0; i < d.length; i += 4) {
    const hi = Math.max(d[i], d[i + 1], d[i + 2]), lo = Math.min(d[i], d[i + 1], d[i + 2]);
    if (d[i + 3] < 128 || hi - lo < 80) continue;
    coloured++;
    hues.add((d[i] >> 6) * 16 + (d[i + 1] >> 6) * 4 + (d[i + 2] >> 6));
  }
  return { coloured, hues: hues.size };
}));
check(plotStats.length >= 5 && plotStats.every((p) => p.coloured > 300 && p.hues >= 4),
      `every plot is drawn: ${plotStats.map((p) => `${p.coloured} coloured px in ${p.hues} hues`).join(", ")}`);
await page.screenshot({ path: screenshotPath });
check(fs.statSync(screenshotPath).size > 20000, `screenshot written to ${screenshotPath}`);

check(errors.length === 0, `no console errors (${errors.join(" | ")})`);
check(requests.length === 0, `no network requests (${requests.join(" ")})`);

// A high-density screen (2 device pixels per CSS pixel): the scene's
// drawing buffer has the screen's pixels and fills its panel.
const hidpi = await browser.newPage({ viewport: { width: 1400, height: 800 }, deviceScaleFactor: 2 });
await hidpi.goto(url.pathToFileURL(page_file).href);
await hidpi.waitForFunction(() => window.roterrView && window.roterrView.ready, null, { timeout: 60000 });
const dims = await hidpi.evaluate(() => {
  const div = document.getElementById("scene"), c = div.querySelector("canvas");
  return { cw: c.width, ch: c.height, sw: c.clientWidth, sh: c.clientHeight,
           dw: div.clientWidth, dh: div.clientHeight };
});
check(dims.cw === 2 * dims.dw && dims.ch === 2 * dims.dh && dims.sw === dims.dw && dims.sh === dims.dh,
      `at 2 device pixels per CSS pixel the scene is ${dims.cw} x ${dims.ch} pixels shown at ` +
      `${dims.sw} x ${dims.sh} in a ${dims.dw} x ${dims.dh} panel`);
await hidpi.close();

// Each plot's widest tick label, measured in the page in its own font,
// against the room its value axis leaves for labels.
function labelFits(page, plots) {
  return page.evaluate((plots) => {
    const ctx = document.createElement("canvas").getContext("2d");
    return plots.map((p) => {
      ctx.font = p.font;
      const widest = Math.max(0, ...p.labels.map((l) => ctx.measureText(l).width / (window.devicePixelRatio || 1)));
      return { key: p.key, widest, room: p.labelRoom, axisSize: p.axisSize, labels: p.labels.join(" ") };
    });
  }, plots);
}

// The reference path: a `roterr run` of the example step logs the
// reference block's p_des_W; the page draws it once (dashed) with a marker
// where the reference is now, and plots the position error. A diagram
// that logs the reference under a name of its own is found by its wiring.
const sourceDir = path.join(here, "../..");
const stepDiagram = JSON.parse(fs.readFileSync(path.join(sourceDir, "diagrams/examples/hover_step.json"), "utf8"));
stepDiagram.log.signals = stepDiagram.log.signals.map((s) =>
  s === "reference.p_des_W" ? { from: "reference.p_des_W", name: "where_to", components: ["a", "b", "c"] } : s);
fs.writeFileSync(path.join(work, "renamed_step.json"), JSON.stringify(stepDiagram));
for (const [name, diagram] of [["step", path.join(sourceDir, "diagrams/examples/hover_step.json")],
                               ["renamed", path.join(work, "renamed_step.json")]]) {
  const out = path.join(work, name);
  execFileSync(roterr, ["-q", "run", diagram, "--out", out, "--view"], { stdio: "inherit" });
  const refPage = await browser.newPage({ viewport: { width: 1400, height: 800 } });
  const refErrors = [];
  refPage.on("pageerror", (e) => refErrors.push(String(e)));
  refPage.on("console", (m) => { if (m.type() === "error") refErrors.push(m.text()); });
  await refPage.goto(url.pathToFileURL(path.join(out, "view", "index.html")).href);
  await refPage.waitForFunction(() => window.roterrView && window.roterrView.ready, null, { timeout: 60000 });
  const at = {};
  for (const t of [0.5, 3.5]) {
    await refPage.evaluate((t) => window.roterrView.setTime(t), t);
    at[t] = await refPage.evaluate(() => window.roterrView.references());
  }
  const refPlots = await refPage.evaluate(() => window.roterrView.plots());
  const keys = refPlots.map((p) => p.key);
  const refFits = await labelFits(refPage, refPlots);
  check(refFits.every((f) => f.widest <= f.room + 0.5),
        `${name}: every tick label fits its axis: ` +
        refFits.map((f) => `${f.key} ${f.widest.toFixed(0)}/${f.room} px`).join(", "));
  const near = (p, q) => p.every((c, k) => Math.abs(c - q[k]) < 1e-6);
  check(at[0.5].length === 1 && at[0.5][0].segments > 100 && near(at[0.5][0].point, [0, 0, 1]) &&
        near(at[3.5][0].point, [1, 0, 1.5]) && keys.includes("ep") && refErrors.length === 0,
        `${name}: one reference path (${at[0.5].length && at[0.5][0].segments} dashes), its marker at ` +
        `${JSON.stringify(at[0.5][0] && at[0.5][0].point)} before the step and ` +
        `${JSON.stringify(at[3.5][0] && at[3.5][0].point)} after, a position error plot ` +
        `(${keys.includes("ep")}), ${refErrors.length} page errors`);
  await refPage.close();
}

// Hard cases, in a folder written here: 40 runs of one experiment (the
// header's run list must not push the controls away), small negative
// values (tick labels with a minus sign and several digits), flat signals
// (a constant z and thrust: a small range around the value, not 0-100), a
// thrust with gaps (NaN), a run that stops being finite (roterr view cuts
// it and says so), and a run of one sample.
const edge = path.join(work, "edge");
fs.rmSync(edge, { recursive: true, force: true });
fs.mkdirSync(path.join(edge, "runs"), { recursive: true });
for (let k = 0; k < 40; k++) {
  const lines = ["time_s,x_m,y_m,z_m,qw,qx,qy,qz,thrust_N"];
  for (let i = 0; i <= 100; i++) {
    const t = i / 100;
    const x = k === 1 && i > 80 ? "nan" : String(0.1 * t * (k + 1) / 40);
    const thrust = k === 2 && i % 10 === 5 ? "" : "9.81";
    lines.push([t, x, -0.0012 + 0.0007 * t, 1.5, 1, 0, 0, 0, thrust].join(","));
  }
  fs.writeFileSync(path.join(edge, "runs", `edge_L${String(k).padStart(2, "0")}.csv`), lines.join("\n") + "\n");
}
fs.writeFileSync(path.join(edge, "runs", "single_S.csv"), "time_s,x_m,y_m,z_m,qw,qx,qy,qz\n0,1,2,3,1,0,0,0\n");
const edgeRun = spawnSync(roterr, ["view", edge], { encoding: "utf8" });
check(edgeRun.status === 0 && /edge_L01\.csv:83, column x_m: 'nan': the page shows the run up to t = 0\.8 s/.test(edgeRun.stderr),
      `roterr view of the hard cases: exit ${edgeRun.status}, ${edgeRun.stderr.trim().split("\n")[0]}`);
const edgePage = await browser.newPage({ viewport: { width: 1400, height: 800 } });
const edgeErrors = [];
edgePage.on("console", (m) => { if (m.type() === "error") edgeErrors.push(m.text()); });
edgePage.on("pageerror", (e) => edgeErrors.push(String(e)));
await edgePage.goto(url.pathToFileURL(path.join(edge, "view", "index.html")).href);
await edgePage.waitForFunction(() => window.roterrView && window.roterrView.ready, null, { timeout: 60000 });
await edgePage.evaluate(() => window.roterrView.selectExperiment("edge"));
await edgePage.waitForTimeout(100);
const layout = await edgePage.evaluate(() => {
  const box = (el) => el.getBoundingClientRect();
  const header = box(document.querySelector("header"));
  // Every control of the header and footer is inside the window and on
  // top at its centre (not covered, not pushed out).
  const controls = [...document.querySelectorAll("header select, header button, footer button, footer input, footer select")];
  const hidden = controls.filter((c) => {
    const b = box(c);
    const x = (b.left + b.right) / 2, y = (b.top + b.bottom) / 2;
    return !(b.width > 0 && b.left >= 0 && b.right <= window.innerWidth && b.top >= 0 &&
             b.bottom <= window.innerHeight && c.contains(document.elementFromPoint(x, y)));
  }).map((c) => c.id || c.tagName);
  const legend = document.getElementById("legend");
  return { headerHeight: header.height, hidden, scrollWidth: document.documentElement.scrollWidth,
           width: window.innerWidth, legendScrolls: legend.scrollHeight > legend.clientHeight,
           boxes: legend.querySelectorAll("input").length, scene: box(document.getElementById("scene")).height };
});
check(layout.hidden.length === 0 && layout.headerHeight < 100 && layout.scrollWidth <= layout.width &&
      layout.scene > 400 && layout.boxes === 40,
      `40 runs: every control in view (hidden: ${layout.hidden.join(" ") || "none"}), header ` +
      `${layout.headerHeight.toFixed(0)} px high, page ${layout.scrollWidth} px wide in ${layout.width}, ` +
      `scene ${layout.scene.toFixed(0)} px high, the run list ${layout.legendScrolls ? "scrolls" : "fits"}`);
const edgePlots = await edgePage.evaluate(() => window.roterrView.plots());
const byKey = Object.fromEntries(edgePlots.map((p) => [p.key, p]));
for (const [key, value] of [["z", 1.5], ["thrust", 9.81]]) {
  const p = byKey[key];
  check(p && p.yMin < value && value < p.yMax && p.yMax - p.yMin < 0.25 * value,
        `a flat ${key} of ${value} gets a small range around it: ${p && p.yMin} to ${p && p.yMax}`);
}
const fits = await labelFits(edgePage, edgePlots);
check(fits.every((f) => f.widest <= f.room + 0.5) && fits.some((f) => f.labels.includes("-")) &&
      new Set(fits.map((f) => f.axisSize)).size === 1,
      "every tick label fits its axis, minus sign included, and the plots' axes line up: " +
      fits.map((f) => `${f.key} ${f.widest.toFixed(0)}/${f.room} px (${f.labels.split(" ")[0]})`).join(", "));
await edgePage.evaluate(() => { window.roterrView.setTime(0.9); });
await edgePage.evaluate(() => window.roterrView.selectExperiment("single"));
await edgePage.evaluate(() => { window.roterrView.setTime(0.5); });
await edgePage.waitForTimeout(100);
check(edgeErrors.length === 0, `the hard cases' page has no console errors (${edgeErrors.join(" | ")})`);
await edgePage.close();
await browser.close();
if (failures) {
  console.log(`${failures} check(s) failed`);
  process.exit(1);
}
console.log("roterr view: every check passed");
