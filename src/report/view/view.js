// gaitscript's walk viewer: one self-contained page, no network. The data
// (a JSON header and Float32 frames, one per control period) are inline;
// everything is drawn on plain canvases.
"use strict";
const M = JSON.parse(document.getElementById("meta").textContent);
const F = (() => {
  const b = atob(document.getElementById("frames").textContent.trim());
  const u = new Uint8Array(b.length);
  for (let i = 0; i < b.length; i++) u[i] = b.charCodeAt(i);
  return new Float32Array(u.buffer);
})();
const K = M.k, O = M.off, N = Math.floor(F.length / K);
const SEGMENTS = ["start-up", "walk", "settle", "stand"];
const LEG = ["#c33", "#d80", "#990", "#393", "#39c", "#63c"];
const $ = (id) => document.getElementById(id);
const f = (i, o) => F[i * K + o];

// --- Kinematics: the leg's rest frame R (columns: out, left, up, trunk
// frame), then the trunk's pose (ZYX roll, pitch, yaw) into the world.
function trunkRot(i) {
  const d = Math.PI / 180;
  const [r, p, y] = [f(i, O.att) * d, f(i, O.att + 1) * d, f(i, O.att + 2) * d];
  const [cr, sr, cp, sp, cy, sy] = [Math.cos(r), Math.sin(r), Math.cos(p), Math.sin(p), Math.cos(y), Math.sin(y)];
  return [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
          sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
          -sp, cp * sr, cp * cr];
}
const mul = (R, v) => [R[0] * v[0] + R[1] * v[1] + R[2] * v[2], R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
                       R[6] * v[0] + R[7] * v[1] + R[8] * v[2]];
// World points (mm) of leg l at frame i: mount, hip, knee, foot (the model's).
function legPoints(i, l) {
  const g = M.legs[l], R = g.rest, T = trunkRot(i), d = Math.PI / 180;
  const q = [0, 1, 2].map((j) => f(i, O.ang + 3 * l + j) * d);
  const u = mul(R, [Math.cos(q[0]), Math.sin(q[0]), 0]), up = [R[2], R[5], R[8]];
  const lin = (a, b, s) => [a[0] + b[0] * s, a[1] + b[1] * s, a[2] + b[2] * s];
  const hip = lin(g.mount, u, g.coxa);
  const dir = (a) => [u[0] * Math.cos(a) + up[0] * Math.sin(a), u[1] * Math.cos(a) + up[1] * Math.sin(a),
                      u[2] * Math.cos(a) + up[2] * Math.sin(a)];
  const knee = lin(hip, dir(q[1]), g.femur);
  const tip = lin(knee, dir(q[1] + q[2]), g.tibia);
  const p0 = [f(i, O.trunk), f(i, O.trunk + 1), f(i, O.trunk + 2)];
  const world = (p) => { const w = mul(T, p); return [w[0] + p0[0], w[1] + p0[1], w[2] + p0[2]]; };
  return [world(g.mount), world(hip), world(knee), world(tip), foot(i, l)];
}
const foot = (i, l) => [0, 1, 2].map((k) => f(i, O.feet + 3 * l + k));
const down = (i, l) => (f(i, O.contacts) >> l) & 1;
function trunkCorners(i) {
  const T = trunkRot(i), [a, b, c] = M.trunk.map((s) => s / 2), out = [];
  const p0 = [f(i, O.trunk), f(i, O.trunk + 1), f(i, O.trunk + 2)];
  for (const z of [c, -c]) for (const [x, y] of [[-a, -b], [a, -b], [a, b], [-a, b]]) {
    const w = mul(T, [x, y, z]);
    out.push([w[0] + p0[0], w[1] + p0[1], w[2] + p0[2]]);
  }
  return out;
}
// Convex hull (monotone chain) of 2-D points.
function hull(pts) {
  const p = pts.slice().sort((a, b) => a[0] - b[0] || a[1] - b[1]);
  if (p.length < 3) return p;
  const cross = (o, a, b) => (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  const lo = [], hi = [];
  for (const q of p) { while (lo.length >= 2 && cross(lo[lo.length - 2], lo[lo.length - 1], q) <= 0) lo.pop(); lo.push(q); }
  for (const q of p.slice().reverse()) { while (hi.length >= 2 && cross(hi[hi.length - 2], hi[hi.length - 1], q) <= 0) hi.pop(); hi.push(q); }
  return lo.slice(0, -1).concat(hi.slice(0, -1));
}

// --- What is known before playing: footholds, the time axis.
const T0 = f(0, O.t), T1 = N > 0 ? f(N - 1, O.t) : T0;
const holds = [];
for (let l = 0; l < 6; l++) for (let i = 0; i < N; i++)
  if (down(i, l) && (i === 0 || !down(i - 1, l))) holds.push([i, l, foot(i, l)]);
// The last frame at or before t. Frame times are float32s (0.1 s is stored
// as 0.100000001): a quarter period of slack keeps 0.1 s at the 0.1 s frame.
const frameAt = (t) => {
  let lo = 0, hi = N - 1;
  const u = t + M.period / 4;
  if (!(u >= T0)) return 0;
  while (lo < hi) { const m = (lo + hi + 1) >> 1; if (f(m, O.t) <= u) lo = m; else hi = m - 1; }
  return lo;
};

// --- The ground: the world's heights on a grid over the walk (none for a
// flat floor), in mm.
const G = M.grid;
function height(x, y) {
  if (!G) return 0;
  const u = Math.min(Math.max((x - G.x0) / G.cell, 0), G.nx - 1.001), v = Math.min(Math.max((y - G.y0) / G.cell, 0), G.ny - 1.001);
  const i = Math.floor(u), j = Math.floor(v), a = u - i, b = v - j, z = (ii, jj) => G.z[jj * G.nx + ii] / 10;
  return (z(i, j) * (1 - a) + z(i + 1, j) * a) * (1 - b) + (z(i, j + 1) * (1 - a) + z(i + 1, j + 1) * a) * b;
}
const groundImage = (() => {
  if (!G) return null;
  let lo = Infinity, hi = -Infinity;
  for (const v of G.z) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  const img = document.createElement("canvas"); img.width = G.nx; img.height = G.ny;
  const c = img.getContext("2d"), d = c.createImageData(G.nx, G.ny);
  for (let k = 0; k < G.z.length; k++) {
    const a = hi > lo ? (G.z[k] - lo) / (hi - lo) : 0;
    d.data.set([246 - 70 * a, 243 - 75 * a, 234 - 90 * a, 255], 4 * k);
  }
  c.putImageData(d, 0, 0);
  return img;
})();

// --- Drawing. Each canvas has a logical size (cv.w × cv.h, CSS pixels)
// and a backing store at the device's pixel ratio, so it is sharp.
let DPR = window.devicePixelRatio || 1; // again at each layout: a zoom changes it
function fit(cv, w, h) {
  cv.w = w; cv.h = h; cv.style.width = w + "px"; cv.style.height = h + "px";
  cv.width = Math.round(w * DPR); cv.height = Math.round(h * DPR);
  cv.getContext("2d").setTransform(DPR, 0, 0, DPR, 0, 0);
}
const num = (v, d) => (v === v ? (Math.abs(v) < 0.5 * 10 ** -d ? 0 : v).toFixed(d) : "–");
const drawn = { frame: -1 };
function line(c, pts, colour, width) {
  c.strokeStyle = colour; c.lineWidth = width; c.beginPath();
  pts.forEach((p, k) => (k ? c.lineTo(p[0], p[1]) : c.moveTo(p[0], p[1]))); c.stroke();
}
function dot(c, p, r, fill, stroke) {
  c.beginPath(); c.arc(p[0], p[1], r, 0, 2 * Math.PI);
  if (fill) { c.fillStyle = fill; c.fill(); }
  if (stroke) { c.strokeStyle = stroke; c.lineWidth = 1.5; c.stroke(); }
}
function drawTop(i) {
  const cv = $("top"), c = cv.getContext("2d"), W = cv.w, H = cv.h, s = W / M.span;
  const cx = f(i, O.trunk), cy = f(i, O.trunk + 1);
  const P = (p) => [W / 2 + (p[0] - cx) * s, H / 2 - (p[1] - cy) * s];
  c.fillStyle = "#fff"; c.fillRect(0, 0, W, H);
  if (groundImage) { // the ground's height, darker higher; world y up
    c.save(); c.imageSmoothingEnabled = false;
    c.setTransform(DPR * s, 0, 0, -DPR * s, DPR * (W / 2 - cx * s), DPR * (H / 2 + cy * s));
    c.drawImage(groundImage, G.x0 - G.cell / 2, G.y0 - G.cell / 2, G.nx * G.cell, G.ny * G.cell);
    c.restore();
  }
  c.strokeStyle = "#eee"; c.lineWidth = 1; c.beginPath();
  for (let g = Math.floor((cx - M.span) / 50) * 50; g < cx + M.span; g += 50) { const x = P([g, 0])[0]; c.moveTo(x, 0); c.lineTo(x, H); }
  for (let g = Math.floor((cy - M.span) / 50) * 50; g < cy + M.span; g += 50) { const y = P([0, g])[1]; c.moveTo(0, y); c.lineTo(W, y); }
  c.stroke();
  for (const [k, l, p] of holds) if (k <= i) dot(c, P(p), 3, null, LEG[l] + "8");
  const path = [];
  // The last 30 s of it: further back it is off the view's edge anyway.
  for (let k = Math.max(0, i - Math.round(30 / M.period)); k <= i; k++) {
    const x = f(k, O.cog); if (x === x) path.push(P([x, f(k, O.cog + 1)]));
  }
  if (path.length > 1) line(c, path, "#e90", 1.5);
  const feet = [];
  for (let l = 0; l < 6; l++) if (down(i, l)) feet.push(foot(i, l));
  const poly = hull(feet.map((p) => [p[0], p[1]]));
  if (poly.length >= 3) {
    c.fillStyle = "rgba(60,160,90,.25)"; c.strokeStyle = "rgba(40,120,60,.8)"; c.lineWidth = 1; c.beginPath();
    poly.forEach((p, k) => { const q = P(p); k ? c.lineTo(q[0], q[1]) : c.moveTo(q[0], q[1]); });
    c.closePath(); c.fill(); c.stroke();
  } else if (poly.length === 2) line(c, poly.map(P), "rgba(40,120,60,.8)", 3);
  const box = trunkCorners(i);
  c.fillStyle = "rgba(200,180,110,.55)"; c.strokeStyle = "#875"; c.lineWidth = 1.5; c.beginPath();
  box.slice(0, 4).forEach((p, k) => { const q = P(p); k ? c.lineTo(q[0], q[1]) : c.moveTo(q[0], q[1]); });
  c.closePath(); c.fill(); c.stroke();
  const legs = [];
  for (let l = 0; l < 6; l++) {
    const pts = legPoints(i, l); legs.push(pts);
    line(c, pts.slice(0, 4).map(P), "#36c", 3);
    dot(c, P(pts[4]), Math.max(2.5, M.foot * s), down(i, l) ? LEG[l] : "#fff", LEG[l]);
    const lab = P(pts[0]); c.fillStyle = "#555"; c.font = "11px sans-serif"; c.fillText(String(l + 1), lab[0] + 3, lab[1] - 3);
  }
  const cog = [f(i, O.cog), f(i, O.cog + 1)], cen = [f(i, O.cen), f(i, O.cen + 1)];
  if (cen[0] === cen[0]) {
    const q = P(cen); line(c, [[q[0] - 6, q[1]], [q[0] + 6, q[1]]], "#135", 2); line(c, [[q[0], q[1] - 6], [q[0], q[1] + 6]], "#135", 2);
    if (cog[0] === cog[0]) line(c, [q, P(cog)], "#d22", 1.5);
  }
  if (cog[0] === cog[0]) dot(c, P(cog), 5, "#d22", "#fff");
  drawn.cog = cog; drawn.centroid = cen; drawn.cogPx = P(cog); drawn.legs = legs; drawn.support = poly;
}
function drawSide(i) {
  const cv = $("side"), c = cv.getContext("2d"), W = cv.w, H = cv.h, s = W / M.span;
  const T = [f(i, O.trunk), f(i, O.trunk + 1), f(i, O.trunk + 2)], yaw = f(i, O.att + 2) * Math.PI / 180;
  const fwd = [-Math.sin(yaw), Math.cos(yaw)], right = [Math.cos(yaw), Math.sin(yaw)];
  const cz = T[2] - M.sideDrop;
  // Seen from the robot's right: its forward to the right, up up.
  const P = (p) => [W / 2 + ((p[0] - T[0]) * fwd[0] + (p[1] - T[1]) * fwd[1]) * s, H * 0.62 - (p[2] - cz) * s];
  c.fillStyle = "#fff"; c.fillRect(0, 0, W, H);
  // The ground under each side's feet: the near (right) side filled, the far a line.
  const side = (legs) => {
    let d = 0;
    for (const l of legs) { const p = foot(i, l); d += ((p[0] - T[0]) * right[0] + (p[1] - T[1]) * right[1]) / legs.length; }
    const pts = [];
    for (let u = -W / 2 / s - 10; u <= W / 2 / s + 10; u += 5) {
      const x = T[0] + right[0] * d + fwd[0] * u, y = T[1] + right[1] * d + fwd[1] * u;
      pts.push([W / 2 + u * s, P([0, 0, height(x, y)])[1]]);
    }
    return pts;
  };
  const near = side([0, 1, 2]), far = side([3, 4, 5]);
  c.fillStyle = "#e4ddd0"; c.beginPath(); c.moveTo(near[0][0], H);
  for (const p of near) c.lineTo(p[0], p[1]);
  c.lineTo(near[near.length - 1][0], H); c.closePath(); c.fill();
  c.setLineDash([4, 3]); line(c, far, "#b9a88c", 1); c.setLineDash([]);
  line(c, near, "#976", 1.5);
  const box = hull(trunkCorners(i).map((p) => P(p)));
  c.fillStyle = "rgba(200,180,110,.55)"; c.strokeStyle = "#875"; c.lineWidth = 1.5; c.beginPath();
  box.forEach((q, k) => (k ? c.lineTo(q[0], q[1]) : c.moveTo(q[0], q[1]))); c.closePath(); c.fill(); c.stroke();
  // Far legs (left, seen from the right) first, lighter.
  for (const l of [3, 4, 5, 0, 1, 2]) {
    const pts = legPoints(i, l), far = l >= 3;
    line(c, pts.slice(0, 4).map(P), far ? "#9ab5e6" : "#36c", far ? 2 : 3);
    dot(c, P(pts[4]), Math.max(2.5, M.foot * s), down(i, l) ? LEG[l] : "#fff", LEG[l]);
  }
  const cog = [f(i, O.cog), f(i, O.cog + 1)];
  if (cog[0] === cog[0]) { const x = P([cog[0], cog[1], 0])[0]; line(c, [[x, 0], [x, H]], "rgba(220,30,30,.5)", 1); }
  c.fillStyle = "#555"; c.font = "11px sans-serif";
  c.fillText(`roll ${num(f(i, O.att), 1)}°  pitch ${num(f(i, O.att + 1), 1)}°  yaw ${num(f(i, O.att + 2), 1)}°  trunk ${num(T[2], 1)} mm up`, 8, 14);
}

// Static plots over the whole run, drawn once (and on a resize); the cursor
// on top each frame.
const plotX = (cv, t) => 40 + (cv.w - 50) * (T1 > T0 ? (t - T0) / (T1 - T0) : 0);
const plotT = (cv, x) => T0 + (x - 40) / (cv.w - 50) * (T1 - T0);
function background(cv, paint) {
  const off = document.createElement("canvas"); off.width = cv.width; off.height = cv.height;
  off.w = cv.w; off.h = cv.h;
  const c = off.getContext("2d"); c.setTransform(DPR, 0, 0, DPR, 0, 0);
  c.fillStyle = "#fff"; c.fillRect(0, 0, off.w, off.h);
  for (let i = 1; i < N; i++) if (f(i, O.seg) === 1) { // walks shaded
    const a = plotX(cv, f(i - 1, O.t)), b = plotX(cv, f(i, O.t));
    c.fillStyle = "#f1f4fa"; c.fillRect(a, 0, b - a + 0.5, off.h - 14);
  }
  paint(c, off.w, off.h, cv);
  // Time ticks at 1, 2 or 5 times a power of ten, about ten of them.
  const raw = (T1 - T0) / 10, mag = 10 ** Math.floor(Math.log10(raw || 1));
  const step = [1, 2, 5, 10].map((k) => k * mag).find((v) => v >= raw) || 1;
  c.fillStyle = "#555"; c.strokeStyle = "#999"; c.font = "11px sans-serif"; c.textAlign = "center";
  for (let t = Math.ceil(T0 / step) * step; t <= T1 + 1e-9; t += step) {
    const x = plotX(cv, t); c.beginPath(); c.moveTo(x, off.h - 14); c.lineTo(x, off.h - 11); c.stroke();
    c.fillText(`${+t.toFixed(6)} s`, Math.min(Math.max(x, 20), off.w - 20), off.h - 1);
  }
  c.textAlign = "start";
  return off;
}
// Series over time; the scale from the walks' periods when `walksOnly`
// (a start-up's spike would flatten the walk), values past it at the edge.
function seriesPaint(series, label, walksOnly) {
  return (c, W, H, cv) => {
    let lo = Infinity, hi = -Infinity;
    const anyWalk = walksOnly && [...Array(N).keys()].some((i) => f(i, O.seg) === 1);
    for (const s of series) for (let i = 0; i < N; i++) {
      if (anyWalk && f(i, O.seg) !== 1) continue;
      const v = s.v(i); if (v === v) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    }
    if (!(hi > lo)) { lo = (lo === Infinity ? 0 : lo) - 1; hi = lo + 2; }
    const Y = (v) => H - 16 - (H - 26) * (Math.min(Math.max(v, lo), hi) - lo) / (hi - lo);
    let peak = -Infinity; // what the scale cuts off, outside the walks
    for (const s of series) for (let i = 0; i < N; i++) { const v = s.v(i); if (v > hi) peak = Math.max(peak, v); }
    if (peak > hi) label = `${label ? label + "; " : ""}outside the walks up to ${peak.toFixed(1)}, cut at the top`;
    c.strokeStyle = "#ccc"; c.beginPath(); c.moveTo(40, Y(lo)); c.lineTo(W - 10, Y(lo)); c.stroke();
    c.fillStyle = "#555"; c.font = "11px sans-serif"; c.fillText(hi.toFixed(1), 2, Y(hi) + 8); c.fillText(lo.toFixed(1), 2, Y(lo));
    for (const s of series) {
      c.strokeStyle = s.colour; c.fillStyle = s.colour; c.lineWidth = 1.2; c.beginPath(); let on = false;
      for (let i = 0; i < N; i++) {
        const v = s.v(i); if (!(v === v)) { on = false; continue; }
        const x = plotX(cv, f(i, O.t)), y = Y(v);
        if (s.dots) { c.fillRect(x - 1, y - 1, 2.5, 2.5); continue; }
        on ? c.lineTo(x, y) : c.moveTo(x, y); on = true;
      }
      if (!s.dots) c.stroke();
    }
    c.font = "11px sans-serif"; let x = 48;
    for (const s of series) { c.fillStyle = s.colour; c.fillText(s.name, x, 11); x += c.measureText(s.name).width + 14; }
    if (label) { c.fillStyle = "#555"; c.fillText(label, W - 10 - c.measureText(label).width, 11); }
  };
}
const bg = {};
function paintLanes(c, W, H, cv) {
  const h = (H - 16) / 6;
  for (let l = 0; l < 6; l++) {
    c.fillStyle = "#555"; c.font = "11px sans-serif"; c.fillText(`leg ${l + 1}`, 2, h * l + h * 0.7);
    c.fillStyle = LEG[l];
    let start = -1;
    for (let i = 0; i <= N; i++) {
      const d = i < N && down(i, l);
      if (d && start < 0) start = i;
      if (!d && start >= 0) {
        const a = plotX(cv, f(start, O.t)), b = plotX(cv, f(i - 1, O.t));
        c.fillRect(a, h * l + 2, Math.max(1, b - a), h - 4); start = -1;
      }
    }
  }
}
const JOINTS = ["coxa", "femur", "tibia"];
function jointBackground() {
  const s = M.servos[$("servo").selectedIndex] || M.servos[0], o = 3 * (s.leg - 1) + s.joint;
  const series = [{ name: "commanded (deg)", colour: "#36c", v: (i) => f(i, O.tgt + o) },
                  { name: "model (deg)", colour: "#999", v: (i) => f(i, O.ang + o) }];
  if (M.robotMode) series.push({ name: "measured on the bus (deg)", colour: "#d22", dots: true,
                                 v: (i) => (f(i, O.sid) === s.id ? f(i, O.sang) : NaN) });
  $("jcap").textContent = `servo ${s.id}: leg ${s.leg} ${JOINTS[s.joint]}: ` +
    (M.robotMode ? "commanded, the model's and measured (one servo is read per period, in turn)"
                 : "commanded and the model's (a simulated run: no servo readings)");
  bg.joint = background($("joint"), seriesPaint(series));
}
for (const s of M.servos) { const o = document.createElement("option"); o.textContent = `${s.id}: leg ${s.leg} ${JOINTS[s.joint]}`; $("servo").appendChild(o); }
$("servo").onchange = (e) => { e.target.blur(); jointBackground(); draw(cur, true); };
// Sizes: the two views fixed, the plots as wide as the page.
function layout() {
  DPR = window.devicePixelRatio || 1;
  fit($("top"), 520, 520); fit($("side"), 520, 250);
  const w = Math.max(480, document.documentElement.clientWidth - 44);
  fit($("deuc"), w, 130); fit($("lanes"), w, 100); fit($("joint"), w, 130);
  bg.deuc = background($("deuc"), seriesPaint([{ name: "d_euc (mm)", colour: "#d22", v: (i) => f(i, O.deuc) }], "", true));
  bg.lanes = background($("lanes"), paintLanes);
  jointBackground();
}
layout();
window.addEventListener("resize", () => { layout(); draw(cur, true); });
function cursor(id, i) {
  const cv = $(id), c = cv.getContext("2d");
  c.setTransform(1, 0, 0, 1, 0, 0); c.drawImage(bg[id], 0, 0); c.setTransform(DPR, 0, 0, DPR, 0, 0);
  const x = plotX(cv, f(i, O.t)); c.strokeStyle = "#000"; c.lineWidth = 1; c.beginPath(); c.moveTo(x, 0); c.lineTo(x, cv.h - 12); c.stroke();
}

// --- The timeline.
let cur = 0, playing = false, simT = T0, last = null;
function place(i) {
  const w = f(i, O.walk), p = f(i, O.phase);
  if (!w || !p) return "";
  const at = (M.places[w - 1] || [])[p - 1] || "";
  return `walk ${w}, phase ${p}${at ? " at " + at : ""}`;
}
function draw(i, force) {
  if (N === 0) return;
  i = Math.max(0, Math.min(N - 1, i));
  if (i === drawn.frame && !force) return;
  cur = i; drawTop(i); drawSide(i); cursor("deuc", i); cursor("lanes", i); cursor("joint", i);
  drawn.frame = i;
  $("scrub").value = i;
  const t = f(i, O.t), seg = SEGMENTS[f(i, O.seg)] || "?";
  $("clock").textContent = `t = ${t.toFixed(2)} s  (${i + 1} / ${N})`;
  const legs = [0, 1, 2, 3, 4, 5].map((l) => (down(i, l) ? String(l + 1) : "·")).join(" ");
  $("info").textContent =
    `t ${t.toFixed(3)} s   ${seg}\n${place(i) || "(outside a walk)"}\n` +
    `CoG       x ${num(drawn.cog[0], 2)}  y ${num(drawn.cog[1], 2)} mm\n` +
    `centroid  x ${num(drawn.centroid[0], 2)}  y ${num(drawn.centroid[1], 2)} mm\n` +
    `d_euc ${num(f(i, O.deuc), 2)} mm   margin ${num(f(i, O.margin), 1)} mm\nfeet down  ${legs}` +
    (M.robotMode && f(i, O.sid) ? `\nread: servo ${f(i, O.sid)} at ${num(f(i, O.sang), 1)}°, load ${num(f(i, O.sread), 0)} %, ` +
      `${num(f(i, O.sread + 1), 1)} V, ${num(f(i, O.sread + 2), 0)} °C` : "");
  const b = document.body.dataset;
  b.frame = i; b.t = t; b.cogXMm = drawn.cog[0]; b.cogYMm = drawn.cog[1];
  b.feet = JSON.stringify(drawn.legs.map((p) => p[3].map((v) => +v.toFixed(3))));
  b.segment = seg; b.place = place(i);
  b.trunk = JSON.stringify(trunkCorners(i).map((p) => p.map((v) => +v.toFixed(3))));
}
function seek(t) { playing = false; $("play").textContent = "▶"; simT = t; draw(frameAt(t)); return cur; }
function step(n) { playing = false; $("play").textContent = "▶"; draw(cur + n); simT = f(cur, O.t); }
function toggle() {
  if (cur >= N - 1) { cur = 0; simT = T0; }
  playing = !playing; $("play").textContent = playing ? "‖" : "▶"; last = null; simT = f(cur, O.t);
}
function tick(now) {
  if (playing) {
    if (last !== null) simT += (now - last) / 1000 * +$("speed").value;
    last = now;
    if (simT >= T1) { simT = T1; playing = false; $("play").textContent = "▶"; }
    draw(frameAt(simT));
  } else last = null;
  requestAnimationFrame(tick);
}
$("speed").onchange = (e) => e.target.blur();
$("play").onclick = toggle; $("back").onclick = () => step(-1); $("fwd").onclick = () => step(1);
$("scrub").max = Math.max(0, N - 1);
$("scrub").oninput = (e) => { playing = false; $("play").textContent = "▶"; draw(+e.target.value); simT = f(cur, O.t); };
for (const id of ["deuc", "lanes", "joint"]) $(id).onclick = (e) => { const r = e.target.getBoundingClientRect(); seek(plotT(e.target, (e.clientX - r.left) * e.target.w / r.width)); };
document.addEventListener("keydown", (e) => {
  if (e.target.tagName === "SELECT") return;
  if (e.key === " ") { toggle(); e.preventDefault(); }
  else if (e.key === "ArrowRight") { step(e.shiftKey ? 10 : 1); e.preventDefault(); }
  else if (e.key === "ArrowLeft") { step(e.shiftKey ? -10 : -1); e.preventDefault(); }
  else if (e.key === "Home") step(-N); else if (e.key === "End") step(N);
});
$("title").textContent = M.title;
$("sub").textContent = `robot ${M.robot} · ${M.note || "world " + M.world} · ${N} control periods of ${(M.period * 1000).toFixed(0)} ms · ${T0.toFixed(2)} to ${T1.toFixed(2)} s`;

// A small API for scripts and tests: seek, step, what was drawn.
window.gaitView = { frames: N, seek, step, frameAt, drawn, time: (i) => f(i, O.t),
  cog: (i) => [f(i, O.cog), f(i, O.cog + 1)] };
document.body.dataset.frames = N;
function fromHash() {
  const h = new URLSearchParams(location.hash.slice(1));
  if (h.has("bench")) { // draws every frame once: the cost of a frame, in ms
    const ms = [], canvases = ["top", "side", "deuc", "lanes", "joint"].map((id) => $(id).getContext("2d"));
    for (let i = 0; i < N; i++) {
      const a = performance.now(); draw(i, true);
      for (const c of canvases) c.getImageData(0, 0, 1, 1); // rasterised, as a shown frame is
      ms.push(performance.now() - a);
    }
    document.body.dataset.drawMsFirst = ms[0].toFixed(3);
    ms.sort((a, b) => a - b);
    document.body.dataset.drawMsMedian = ms[ms.length >> 1].toFixed(3);
    document.body.dataset.drawMsP99 = ms[Math.floor(ms.length * 0.99)].toFixed(3);
    document.body.dataset.drawMsMax = ms[ms.length - 1].toFixed(3);
  }
  if (h.has("t")) seek(+h.get("t")); else draw(0, true);
  return h.has("t") || h.has("bench");
}
window.addEventListener("hashchange", fromHash);
if (!fromHash() && N > 1) toggle();
requestAnimationFrame(tick);
