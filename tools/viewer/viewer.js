// roterr view: the runs of window.ROTERR_DATA (data.js, written by `roterr
// view`) replayed in a three.js scene with uPlot plots on one clock.
// Classic scripts only, so the page works opened from disk (file://).
(function () {
  "use strict";
  const scriptStart = performance.now();  // data.js and the libraries are parsed by now
  const DATA = window.ROTERR_DATA;
  // Each run's series arrive as base64 of little-endian float64 (time) and
  // float32 (the rest): typed arrays, with no number text to parse.
  function decode(base64, Type) {
    if (Uint8Array.fromBase64) return new Type(Uint8Array.fromBase64(base64).buffer);
    const bytes = atob(base64);
    const buffer = new ArrayBuffer(bytes.length);
    const u8 = new Uint8Array(buffer);
    for (let i = 0; i < bytes.length; i++) u8[i] = bytes.charCodeAt(i);
    return new Type(buffer);
  }
  for (const run of DATA.runs) {
    run.t = decode(run.t64, Float64Array);
    for (const [key, value] of Object.entries(run.f32)) run[key] = decode(value, Float32Array);
    delete run.t64;
    delete run.f32;
  }
  const $ = (id) => document.getElementById(id);
  const experiments = [...new Set(DATA.runs.map((r) => r.experiment))];
  const state = { experiment: experiments[0], t: 0, playing: false, speed: 1, hidden: new Set() };

  // ---------------------------------------------------------------- scene
  const sceneDiv = $("scene");
  // A browser without a GPU (software WebGL, as headless chromium) pays
  // for every round trip to its GPU process before the first frame: the
  // canvas gets its size before its context exists (resizing a drawing
  // buffer is one), no multisampling or stencil buffer, and one flat-colour
  // shader program for every object (below).
  // (three.js takes the canvas's size as the renderer's size in CSS
  // pixels; a high-density screen then resizes it once, to its pixels.)
  const canvas = document.createElement("canvas");
  const pixelRatio = window.devicePixelRatio || 1;
  canvas.width = sceneDiv.clientWidth;
  canvas.height = sceneDiv.clientHeight;
  canvas.style.width = sceneDiv.clientWidth + "px";
  canvas.style.height = sceneDiv.clientHeight + "px";
  sceneDiv.appendChild(canvas);
  // The drawing buffer is kept between frames, so the picture can be read
  // back (saved from the browser's menu, checked by the tests).
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, stencil: false,
                                             preserveDrawingBuffer: true });
  if (pixelRatio !== 1) renderer.setPixelRatio(pixelRatio);
  renderer.setClearColor(0xffffff);
  // Every object, line or mesh, is drawn by one small unlit shader (a flat
  // colour, optionally translucent): one tiny program to compile instead
  // of three.js's line and mesh programs, which took a quarter of the load
  // in software WebGL. The small vehicles look the same.
  const FLAT_VERTEX = "precision highp float;\nuniform mat4 modelViewMatrix;\nuniform mat4 projectionMatrix;\n" +
    "attribute vec3 position;\nvoid main() { gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0); }";
  const FLAT_FRAGMENT = "precision mediump float;\nuniform vec3 color;\nuniform float opacity;\n" +
    "void main() { gl_FragColor = vec4(color, opacity); }";
  function flat(color, opacity = 1) {
    const material = new THREE.RawShaderMaterial({
      vertexShader: FLAT_VERTEX, fragmentShader: FLAT_FRAGMENT,
      uniforms: { color: { value: new THREE.Color(color) }, opacity: { value: opacity } },
      transparent: opacity < 1,
    });
    material.color = material.uniforms.color.value;
    return material;
  }
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 500);
  camera.up.set(0, 0, 1);  // world z up, as the runs' frame W
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  // Frames are drawn when something changed (time, camera, a toggle), not
  // sixty times a second: an idle page costs no CPU.
  let dirty = true;
  const invalidate = () => { dirty = true; };
  controls.addEventListener("change", invalidate);
  // Lines in one colour each (no per-vertex colours, as three's grid and
  // axes helpers have), so they share the flat shader.
  function segments(points, material) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.Float32BufferAttribute(points, 3));
    return new THREE.LineSegments(geometry, material);
  }
  // The ground grid in the x-y plane: 20 m, a line every 0.5 m.
  const gridPoints = [];
  for (let k = -20; k <= 20; k++) {
    const c = k / 2;
    gridPoints.push(c, -10, 0, c, 10, 0, -10, c, 0, 10, c, 0);
  }
  scene.add(segments(gridPoints, flat(0xdddddd)));
  // Axes x red, y green, z blue; one geometry per axis, scaled per use.
  const AXIS_MATERIALS = [0xff0000, 0x00aa00, 0x0000ff].map((color) => flat(color));
  const AXIS_GEOMETRIES = [[1, 0, 0], [0, 1, 0], [0, 0, 1]].map((e) => {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.Float32BufferAttribute([0, 0, 0, ...e], 3));
    return geometry;
  });
  function makeAxes(size) {
    const g = new THREE.Group();
    for (let i = 0; i < 3; i++) g.add(new THREE.LineSegments(AXIS_GEOMETRIES[i], AXIS_MATERIALS[i]));
    g.scale.setScalar(size);
    return g;
  }
  scene.add(makeAxes(0.5));

  // A quadrotor: body, four arms and rotors in the X, and its body axes.
  // Geometries are shared by every vehicle, materials by a colour's.
  const L = 0.153;
  const GEOMETRY = {
    body: new THREE.BoxGeometry(0.12, 0.12, 0.04),
    arm: new THREE.BoxGeometry(L, 0.015, 0.015),
    rotor: new THREE.CylinderGeometry(0.06, 0.06, 0.005, 24),
    start: new THREE.SphereGeometry(0.04, 16, 12),
    end: new THREE.SphereGeometry(0.03, 16, 12),
  };
  const materials = new Map();
  function materialsOf(color) {
    if (!materials.has(color))
      materials.set(color, {
        solid: flat(color),
        rotor: flat(color, 0.45),
        marker: flat(color),
        line: flat(color),
      });
    return materials.get(color);
  }
  const START_MATERIAL = flat(0x333333);

  function makeVehicle(color) {
    const g = new THREE.Group();
    const m = materialsOf(color);
    g.add(new THREE.Mesh(GEOMETRY.body, m.solid));
    for (let i = 0; i < 4; i++) {
      const a = Math.PI / 4 + i * Math.PI / 2;
      const arm = new THREE.Mesh(GEOMETRY.arm, m.solid);
      arm.position.set(Math.cos(a) * L / 2, Math.sin(a) * L / 2, 0);
      arm.rotation.z = a;
      g.add(arm);
      const rotor = new THREE.Mesh(GEOMETRY.rotor, m.rotor);
      rotor.rotation.x = Math.PI / 2;
      rotor.position.set(Math.cos(a) * L, Math.sin(a) * L, 0.02);
      g.add(rotor);
    }
    g.add(makeAxes(0.25));  // body x red, y green, z blue
    return g;
  }

  // Per run: its vehicle, trail and markers, built when its experiment is
  // first shown.
  const views = DATA.runs.map((run) => ({ run, built: false }));
  function buildView(view) {
    if (view.built) return;
    const run = view.run;
    const vehicle = makeVehicle(run.color);
    const points = new Float32Array(run.t.length * 3);
    for (let i = 0; i < run.t.length; i++) {
      points[3 * i] = run.x[i]; points[3 * i + 1] = run.y[i]; points[3 * i + 2] = run.z[i];
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(points, 3));
    const trail = new THREE.Line(geometry, materialsOf(run.color).line);
    const start = new THREE.Mesh(GEOMETRY.start, START_MATERIAL);
    start.position.set(run.x[0], run.y[0], run.z[0]);
    const n = run.t.length - 1;
    const end = new THREE.Mesh(GEOMETRY.end, materialsOf(run.color).marker);
    end.position.set(run.x[n], run.y[n], run.z[n]);
    const group = new THREE.Group();
    group.add(vehicle, trail, start, end);
    scene.add(group);
    Object.assign(view, { vehicle, trail, group, built: true });
  }

  // The goals (set-point references) of the shown experiment: a ring on
  // the ground's level at each, green.
  const goalGroup = new THREE.Group();
  scene.add(goalGroup);
  const GOAL_GEOMETRY = new THREE.TorusGeometry(0.12, 0.012, 8, 32);
  const GOAL_MATERIAL = flat(0x00aa00);
  let goals = [];
  function showGoals() {
    goalGroup.clear();
    const seen = new Set();
    goals = [];
    for (const v of views) {
      if (v.run.experiment !== state.experiment || !v.run.goal) continue;
      const key = v.run.goal.join(",");
      if (seen.has(key)) continue;
      seen.add(key);
      const ring = new THREE.Mesh(GOAL_GEOMETRY, GOAL_MATERIAL);
      ring.position.set(...v.run.goal);
      goalGroup.add(ring);
      goals.push(v.run.goal.slice());
    }
  }

  // The reference paths of the shown experiment (logged p_des_W: a step,
  // a set point, a trajectory), each drawn once however many runs flew it:
  // a dark grey dashed line, and a small dark grey ring where the reference
  // is at the current time (no metric's colour, and not the start's ball).
  const referenceGroup = new THREE.Group();
  scene.add(referenceGroup);
  const REFERENCE_MATERIAL = flat(0x444444);
  const REFERENCE_POINT_GEOMETRY = new THREE.TorusGeometry(0.05, 0.01, 8, 24);
  let references = [];  // { run, line, point }
  function referenceKey(run) {
    const n = run.rx.length, picks = [0, n >> 2, n >> 1, (3 * n) >> 2, n - 1];
    return n + ":" + picks.map((i) => [run.rx[i], run.ry[i], run.rz[i]].join(",")).join(";");
  }
  function showReferences() {
    referenceGroup.clear();
    references = [];
    const seen = new Set();
    for (const v of views) {
      const run = v.run;
      if (run.experiment !== state.experiment || !run.rx) continue;
      const key = referenceKey(run);
      if (seen.has(key)) continue;
      seen.add(key);
      // Dashes: every other segment between samples with finite values.
      const points = [];
      for (let i = 0; i + 1 < run.rx.length; i += 2) {
        const a = [run.rx[i], run.ry[i], run.rz[i]], b = [run.rx[i + 1], run.ry[i + 1], run.rz[i + 1]];
        if ([...a, ...b].every(Number.isFinite)) points.push(...a, ...b);
      }
      const line = segments(points, REFERENCE_MATERIAL);
      const point = new THREE.Mesh(REFERENCE_POINT_GEOMETRY, REFERENCE_MATERIAL);
      referenceGroup.add(line, point);
      references.push({ run, line, point, segments: points.length / 6 });
    }
  }

  function visibleViews() {
    const shown = views.filter((v) => v.run.experiment === state.experiment);
    shown.forEach(buildView);
    return shown;
  }

  // The sample at or before t (the data is decimated: its own accuracy).
  function sampleAt(run, t) {
    let lo = 0, hi = run.t.length - 1;
    if (t <= run.t[0]) return 0;
    if (t >= run.t[hi]) return hi;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (run.t[mid] <= t) lo = mid; else hi = mid;
    }
    return lo;
  }

  function duration() {
    return Math.max(...visibleViews().map((v) => v.run.t[v.run.t.length - 1]));
  }

  function resize() {
    const w = sceneDiv.clientWidth, h = sceneDiv.clientHeight;
    const size = renderer.getSize(new THREE.Vector2());
    if (size.x !== w || size.y !== h) renderer.setSize(w, h);
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
    invalidate();
  }

  function bounds() {
    const box = new THREE.Box3();
    for (const v of visibleViews()) {
      v.trail.geometry.computeBoundingBox();
      box.union(v.trail.geometry.boundingBox);
    }
    for (const r of references) {
      r.line.geometry.computeBoundingBox();
      if (!r.line.geometry.boundingBox.isEmpty()) box.union(r.line.geometry.boundingBox);
    }
    return box;
  }

  function setCamera(kind) {
    const box = bounds();
    const c = box.getCenter(new THREE.Vector3());
    const size = Math.max(box.getSize(new THREE.Vector3()).length(), 2);
    controls.target.copy(c);
    if (kind === "side") camera.position.set(c.x + 1.6 * size, c.y, c.z);        // looks along -x: y-z
    else if (kind === "top") camera.position.set(c.x, c.y - 1e-3, c.z + 1.6 * size); // x-y
    else camera.position.set(c.x + size, c.y - 1.2 * size, c.z + 0.8 * size);
    controls.update();
    invalidate();
  }

  // ---------------------------------------------------------------- plots
  const PLOTS = [
    ["x", "x [m]"], ["y", "y [m]"], ["z", "z [m]"], ["tilt_deg", "tilt err [deg]"],
    ["yaw_err_deg", "yaw err [deg]"], ["ep", "pos err [m]"], ["eR", "|e_R|"], ["thrust", "thrust [N]"],
  ];
  let plots = [];

  function buildPlots() {
    const div = $("plots");
    div.innerHTML = "";
    const runs = visibleViews().map((v) => v.run);
    const t = runs.reduce((a, r) => (r.t.length > a.length ? r.t : a), []);
    plots = [];
    axisWidth = 0;
    const shown = PLOTS.filter(([key]) => runs.some((r) => r[key]));
    // The plots share the panel's height (each has its title above it, so
    // no label is cut short), down to a readable minimum; below that the
    // panel scrolls.
    const height = Math.max(60, Math.floor((div.clientHeight - 30) / Math.max(shown.length, 1)) - 20);
    for (const [index, [key, label]] of shown.entries()) {
      // Time ticks are labelled under the last plot only (the grid lines
      // stay in all): the plots share the time axis.
      const last = index === shown.length - 1;
      // Every run resampled on the longest run's times (same rate).
      const data = [Array.from(t)];
      for (const r of runs) {
        const column = new Array(t.length).fill(null);
        const v = r[key];
        if (v) for (let i = 0; i < Math.min(v.length, t.length); i++) if (Number.isFinite(v[i])) column[i] = v[i];
        data.push(column);
      }
      const el = document.createElement("div");
      el.className = "plot";
      div.appendChild(el);
      const u = withCpuCanvas(() => new uPlot({
        title: label, width: Math.max(div.clientWidth - 12, 200), height: height + (last ? 24 : 0),
        legend: { show: false },
        cursor: { sync: { key: "roterr" }, drag: { x: false, y: false } },
        scales: { x: { time: false }, y: { range: valueRange } },
        axes: [last ? { size: 30 } : { size: 6, values: (u, splits) => splits.map(() => "") },
               { size: valueAxisSize, space: 18, values: tickLabels }],
        series: [{ label: "t" }, ...runs.map((r) => ({ label: r.label, stroke: r.color, width: 1,
          show: !state.hidden.has(r.label) }))],
        hooks: { draw: [(u) => drawCursor(u)] },
      }, data, el));
      u.over.addEventListener("click", () => {
        const left = u.cursor.left;
        if (left != null && left >= 0) setTime(u.posToVal(left, "x"));
      });
      plots.push({ u, key, runs, el });
    }
    // The plots share the time axis: each gets the widest value axis any
    // of them needs, so their times line up. uPlot lays a plot out in a
    // microtask after making it; this runs after those.
    const built = plots;
    queueMicrotask(() => {
      if (built !== plots) return;  // rebuilt meanwhile
      for (const p of plots) {
        if (p.u.axes[1]._size !== axisWidth) p.u.setSize({ width: p.u.width, height: p.u.height });
        const title = p.el.querySelector(".u-title");
        if (title) title.style.paddingLeft = (axisWidth + 4) + "px";
      }
    });
  }

  // The value axis as wide as its longest tick label (a minus sign and
  // five digits need more than a fixed width), and no narrower than the
  // other plots' (axisWidth, reset per build of the plots).
  let axisWidth = 0;
  function valueAxisSize(u, values, axisIdx, cycleNum) {
    const axis = u.axes[axisIdx];
    // Each layout cycle's ticks are measured (a later cycle may have wider
    // ones than the first, as -0.025 after -0.05); the size never shrinks
    // within a build, so the layout converges.
    let size = axis.ticks.size + axis.gap + 2;
    const longest = (values || []).reduce((a, v) => (String(v).length > a.length ? String(v) : a), "");
    if (longest !== "") {
      u.ctx.font = axis.font[0];
      size += u.ctx.measureText(longest).width / (window.devicePixelRatio || 1);
    }
    axisWidth = Math.max(axisWidth, Math.ceil(size), 40, cycleNum > 1 ? axis._size || 0 : 0);
    return axisWidth;
  }

  // A value axis around the data; a flat signal (a constant, or one that
  // varies by float rounding only) gets a small range around its value
  // rather than uPlot's 0-100, and a plot with no value a unit range.
  function valueRange(u, min, max) {
    if (min == null || max == null || !Number.isFinite(min) || !Number.isFinite(max)) return [0, 1];
    const mid = (min + max) / 2, magnitude = Math.max(Math.abs(min), Math.abs(max));
    if (max - min <= 1e-6 * magnitude || max - min < 1e-12) {
      const pad = magnitude > 0 ? 0.1 * magnitude : 1;
      return [mid - pad, mid + pad];
    }
    return uPlot.rangeNum(min, max, 0.1, true);
  }

  // Tick labels with as many digits as the tick spacing needs, so that a
  // spacing of 0.025 reads -0.025, not -0.03, and a signal of a few
  // micrometres reads 2e-5, 4e-5, not 0, 0, 0 (uPlot's own labels stop at a
  // few decimals). Plain decimals while the values reach 0.001; below,
  // powers of ten with the mantissa digits the spacing needs.
  function tickLabels(u, splits) {
    if (splits.length < 2) return splits.map((v) => String(v));
    const step = Math.abs(splits[1] - splits[0]);
    if (!(step > 0)) return splits.map((v) => String(v));
    // The decimals that write the step exactly (0.025: 3), at most 12.
    let decimals = 0;
    while (decimals < 12 && Math.abs(Math.round(step * 10 ** decimals) - step * 10 ** decimals) >
           1e-6 * step * 10 ** decimals) decimals++;
    const largest = Math.max(...splits.map(Math.abs));
    const zero = (v) => Math.abs(v) < step / 2;
    if (largest >= 1e-3) return splits.map((v) => (zero(v) ? 0 : v).toFixed(decimals));
    const mantissa = Math.max(0, Math.min(12, decimals + Math.floor(Math.log10(largest))));
    return splits.map((v) => (zero(v) ? "0" : v.toExponential(mantissa)));
  }

  // uPlot's canvases asked for as CPU-backed (the willReadFrequently hint):
  // a browser drawing 2-D canvases through software WebGL (SwiftShader:
  // no GPU, as in headless chromium) spends a second on the plots' lines
  // otherwise, and small plots draw as fast on the CPU anywhere.
  function withCpuCanvas(make) {
    const proto = HTMLCanvasElement.prototype;
    const getContext = proto.getContext;
    proto.getContext = function (type, options) {
      return getContext.call(this, type,
                             type === "2d" ? { ...options, willReadFrequently: true } : options);
    };
    try { return make(); } finally { proto.getContext = getContext; }
  }

  function drawCursor(u) {
    const x = u.valToPos(state.t, "x", true);
    const ctx = u.ctx;
    ctx.save();
    ctx.strokeStyle = "#000";
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.moveTo(x, u.bbox.top);
    ctx.lineTo(x, u.bbox.top + u.bbox.height);
    ctx.stroke();
    ctx.restore();
  }

  // ---------------------------------------------------------------- legend
  function buildLegend() {
    const legend = $("legend");
    legend.innerHTML = "";
    for (const v of visibleViews()) {
      const label = document.createElement("label");
      const box = document.createElement("input");
      box.type = "checkbox";
      box.checked = !state.hidden.has(v.run.label);
      box.dataset.label = v.run.label;
      box.addEventListener("change", () => toggle(v.run.label, box.checked));
      const sw = document.createElement("span");
      sw.className = "swatch";
      sw.style.background = v.run.color;
      label.append(box, sw, document.createTextNode(v.run.label));
      legend.appendChild(label);
    }
  }

  function toggle(label, on) {
    if (on) state.hidden.delete(label); else state.hidden.add(label);
    for (const p of plots)
      p.runs.forEach((r, i) => { if (r.label === label) p.u.setSeries(i + 1, { show: on }); });
    for (const box of document.querySelectorAll("#legend input"))
      if (box.dataset.label === label) box.checked = on;
    update();
  }

  // ---------------------------------------------------------------- time
  function setTime(t) {
    state.t = Math.min(Math.max(t, 0), duration());
    update();
  }

  function update() {
    for (const v of views) {
      if (!v.built) continue;
      const shown = v.run.experiment === state.experiment && !state.hidden.has(v.run.label);
      v.group.visible = shown;
      if (!shown) continue;
      const i = sampleAt(v.run, state.t);
      const r = v.run;
      v.vehicle.position.set(r.x[i], r.y[i], r.z[i]);
      v.vehicle.quaternion.set(r.qx[i], r.qy[i], r.qz[i], r.qw[i]).normalize();
      v.trail.geometry.setDrawRange(0, i + 1);
    }
    for (const ref of references) {
      const r = ref.run, i = sampleAt(r, state.t);
      const p = [r.rx[i], r.ry[i], r.rz[i]];
      ref.point.visible = p.every(Number.isFinite);
      if (ref.point.visible) ref.point.position.set(...p);
    }
    invalidate();
    $("clock").textContent = "t = " + state.t.toFixed(3) + " s";
    $("slider").value = String(Math.round(1000 * state.t / duration()));
    for (const p of plots) p.u.redraw(false, false);
  }

  function selectExperiment(name) {
    state.experiment = name;
    $("experiment").value = name;
    buildLegend();
    resize();  // the legend may have changed the header's height
    buildPlots();
    showGoals();
    showReferences();
    setCamera("3d");
    setTime(state.t);
  }

  let last = null;
  function frame(now) {
    if (state.playing && last != null) {
      const t = state.t + state.speed * (now - last) / 1000;
      if (t >= duration()) { state.playing = false; $("play").textContent = "play"; }
      setTime(t);
    }
    last = now;
    controls.update();
    if (dirty) {
      dirty = false;
      renderer.render(scene, camera);
    }
    if (!window.roterrView.ready) {
      // The first frame is drawn: the page is loaded.
      window.roterrView.loadMs.firstFrame = performance.now();
      window.roterrView.ready = true;
    }
    requestAnimationFrame(frame);
  }

  function step(sign) {
    setTime(state.t + sign / DATA.rate_hz);
  }

  function changeSpeed(dir) {
    const s = $("speed");
    s.selectedIndex = Math.min(Math.max(s.selectedIndex + dir, 0), s.options.length - 1);
    state.speed = Number(s.value);
  }

  // ---------------------------------------------------------------- wiring
  for (const e of experiments) {
    const o = document.createElement("option");
    o.textContent = e;
    $("experiment").appendChild(o);
  }
  $("experiment").addEventListener("change", (e) => selectExperiment(e.target.value));
  $("cam-3d").onclick = () => setCamera("3d");
  $("cam-side").onclick = () => setCamera("side");
  $("cam-top").onclick = () => setCamera("top");
  $("play").onclick = () => { state.playing = !state.playing; $("play").textContent = state.playing ? "pause" : "play"; };
  $("back").onclick = () => step(-1);
  $("forward").onclick = () => step(1);
  $("speed").onchange = (e) => { state.speed = Number(e.target.value); };
  $("slider").oninput = (e) => setTime(Number(e.target.value) / 1000 * duration());
  window.addEventListener("keydown", (e) => {
    if (e.target.tagName === "SELECT") return;
    if (e.key === " ") { e.preventDefault(); $("play").click(); }
    else if (e.key === "ArrowRight") step(1);
    else if (e.key === "ArrowLeft") step(-1);
    else if (e.key === "]") changeSpeed(1);
    else if (e.key === "[") changeSpeed(-1);
  });
  window.addEventListener("resize", () => { resize(); buildPlots(); update(); });
  resize();
  selectExperiment(state.experiment);
  requestAnimationFrame(frame);

  // A small API, for tests and for driving the page from a console.
  window.roterrView = {
    experiments: () => experiments.slice(),
    selectExperiment,
    setTime,
    time: () => state.t,
    goals: () => goals.map((g) => g.slice()),
    // The reference paths drawn: the run each comes from, its dashes, and
    // where its marker is now.
    references: () => references.map((r) => ({
      file: r.run.file, segments: r.segments, point: r.point.position.toArray(), visible: r.point.visible,
    })),
    toggle,
    play: (on) => { state.playing = on; },
    plots: () => plots.map((p) => ({
      key: p.key, shown: p.runs.map((r, i) => ({ label: r.label, show: p.u.series[i + 1].show })),
      // The value axis: its range, width, tick labels and their font.
      yMin: p.u.scales.y.min, yMax: p.u.scales.y.max, axisSize: p.u.axes[1]._size,
      labelRoom: p.u.axes[1]._size - p.u.axes[1].ticks.size - p.u.axes[1].gap,
      labels: (p.u.axes[1]._values || []).map(String), font: p.u.axes[1].font[0],
    })),
    vehicles: () => visibleViews().map((v) => ({
      label: v.run.label, experiment: v.run.experiment, color: v.run.color, file: v.run.file,
      visible: v.group.visible,
      position: v.vehicle.position.toArray(),
      quaternion: [v.vehicle.quaternion.w, v.vehicle.quaternion.x, v.vehicle.quaternion.y, v.vehicle.quaternion.z],
      meshColor: "#" + v.vehicle.children[0].material.color.getHexString(),
    })),
    // Milliseconds from navigation start: until this script ran (HTML,
    // libraries and data.js parsed), until the scene and plots were built,
    // and until the first frame was drawn (then ready is true).
    loadMs: { scripts: scriptStart, built: performance.now(), firstFrame: null },
    ready: false,
  };
})();
