// The trivolve dashboard's only script (served from /assets/dashboard.js;
// the pages allow no inline script). It asks for confirmation before a
// cancel, and on a job's page follows /jobs/{id}/events (server-sent
// events: stored ones first, then live ones) to draw the convergence chart,
// the islands, the event log and the best mesh without reloading.
// The canvases expose what they drew (data-points, data-triangles) for tests.
"use strict";

document.addEventListener("DOMContentLoaded", () => {
  for (const form of document.querySelectorAll("form[data-confirm]")) {
    form.addEventListener("submit", (e) => {
      if (!window.confirm(form.dataset.confirm)) e.preventDefault();
    });
  }
  const page = document.getElementById("job-page");
  if (page) followJob(page);
});

const COLOURS = ["#2457c5", "#c2410c", "#047857", "#7c3aed", "#be123c", "#0e7490", "#a16207", "#4338ca"];

function colour(i) {
  return COLOURS[i % COLOURS.length];
}

function count(n, noun) {
  return n + " " + noun + (n === 1 ? "" : "s");
}

function fmt(x) {
  return typeof x === "number" && isFinite(x) ? x.toPrecision(7) : "-";
}

function followJob(page) {
  const id = page.dataset.job;
  const base = "/jobs/" + encodeURIComponent(id);
  const chart = new Chart(document.getElementById("chart"));
  const mesh = new MeshView(document.getElementById("mesh"), base + "/mesh.bin");
  const criteria = new Refresher(base + "/criteria.json", renderCriteria);
  const log = document.getElementById("log");
  let lastBest = null;

  function logLine(seq, ms, text) {
    const li = document.createElement("li");
    li.value = seq;
    li.textContent = new Date(ms).toISOString().slice(11, 19) + "  " + text;
    log.appendChild(li);
    log.dataset.events = String(Number(log.dataset.events) + 1);
    log.scrollTop = log.scrollHeight;
  }

  function setText(elementId, text) {
    const el = document.getElementById(elementId);
    if (el) el.textContent = text;
  }

  const source = new EventSource(base + "/events");
  source.addEventListener("progress", (e) => {
    const p = JSON.parse(e.data);
    chart.add(p.islands);
    renderIslands(p.islands);
    setText("epoch", String(p.epoch));
    setText("generation", String(p.generation));
    setText("total", String(p.total_generations));
    // A Pareto job has a front, not one best: its size and hypervolume.
    const pareto = p.hypervolume !== null && p.hypervolume !== undefined;
    const quality = pareto ? "front " + p.front_size + ", hypervolume " + fmt(p.hypervolume) : "best " + fmt(p.best_cost);
    setText("best", pareto ? quality : fmt(p.best_cost));
    logLine(p.sequence, p.unix_ms, "epoch " + p.epoch + ": generation " + p.generation + "/" + p.total_generations +
      ", " + quality + ", " + count(p.islands_running, "island") + " on " + count(p.workers, "worker"));
    if (!pareto && p.best_cost !== lastBest) {
      lastBest = p.best_cost;
      mesh.refresh();
      criteria.refresh();
    }
  });
  source.addEventListener("state", (e) => {
    const s = JSON.parse(e.data);
    const el = document.getElementById("state");
    if (el) {
      el.textContent = s.state;
      el.className = "state " + s.state;
    }
    page.dataset.state = s.state;
    setText("stop", s.stop_reason);
    logLine(s.sequence, s.unix_ms, "state " + s.state + (s.stop_reason !== "-" ? " (" + s.stop_reason + ")" : "") +
      (s.error ? ": " + s.error : ""));
    if (s.state === "succeeded" || s.state === "failed" || s.state === "cancelled") {
      for (const f of document.querySelectorAll("form.cancel")) f.remove();
      mesh.refresh();
      criteria.refresh();
    }
  });
  source.addEventListener("worker_lost", (e) => {
    const w = JSON.parse(e.data);
    logLine(w.sequence, w.unix_ms, "worker " + w.worker + " lost (" + w.reason + "): islands " + w.islands.join(", "));
  });
  source.addEventListener("islands_moved", (e) => {
    const m = JSON.parse(e.data);
    const moves = m.moves.map((x) => "island " + x.island + " " + (x.from_worker || "(new)") + " -> " + x.to_worker);
    logLine(m.sequence, m.unix_ms, "islands moved: " + moves.join("; "));
  });
  source.addEventListener("coordinator_restarted", (e) => {
    const r = JSON.parse(e.data);
    logLine(r.sequence, r.unix_ms, "coordinator restarted, resumed at epoch " + r.resumed_epoch);
  });
  source.addEventListener("failure", (e) => {
    logLine(0, Date.now(), "event stream interrupted: " + JSON.parse(e.data).message + " (reconnecting)");
  });
  source.addEventListener("end", () => source.close());
  mesh.refresh();
  criteria.refresh();
}

function renderIslands(islands) {
  const body = document.querySelector("#islands tbody");
  if (!body) return;
  body.replaceChildren(...islands.map((i) => {
    const tr = document.createElement("tr");
    for (const v of [String(i.island), String(i.generation), fmt(i.best), fmt(i.mean), i.worker || "-"]) {
      const td = document.createElement("td");
      td.textContent = v;
      tr.appendChild(td);
    }
    tr.firstChild.style.color = colour(i.island);
    return tr;
  }));
}

function renderCriteria(data) {
  const body = document.querySelector("#criteria tbody");
  if (!body) return;
  body.replaceChildren(...data.criteria.map((c) => {
    const tr = document.createElement("tr");
    const name = document.createElement("td");
    name.textContent = c.code;
    name.title = c.name;
    tr.appendChild(name);
    for (const v of [c.best, c.delaunay]) {
      const td = document.createElement("td");
      td.textContent = fmt(v);
      tr.appendChild(td);
    }
    return tr;
  }));
}

// Fetches a JSON endpoint again when asked, one request at a time (a request
// asked for while one runs is made once after it).
class Refresher {
  constructor(url, render) {
    this.url = url;
    this.render = render;
    this.busy = false;
    this.again = false;
  }

  refresh() {
    if (this.busy) {
      this.again = true;
      return;
    }
    this.busy = true;
    fetch(this.url, { credentials: "same-origin" })
      .then((r) => (r.ok ? r.json() : null))
      .then((data) => { if (data) this.render(data); })
      .catch(() => {})
      .finally(() => {
        this.busy = false;
        if (this.again) {
          this.again = false;
          this.refresh();
        }
      });
  }
}

// Best and mean cost per island against the generation.
class Chart {
  constructor(canvas) {
    this.canvas = canvas;
    this.series = new Map(); // island -> [{g, best, mean}]
    this.count = 0;
  }

  add(islands) {
    for (const i of islands) {
      if (!this.series.has(i.island)) this.series.set(i.island, []);
      const s = this.series.get(i.island);
      if (s.length && s[s.length - 1].g >= i.generation) continue; // a replayed epoch
      s.push({ g: i.generation, best: i.best, mean: i.mean });
      this.count += 1;
    }
    this.draw();
  }

  draw() {
    const c = this.canvas, ctx = c.getContext("2d");
    const W = c.width, H = c.height, L = 70, R = 10, T = 10, B = 30;
    ctx.clearRect(0, 0, W, H);
    let gMax = 1, lo = Infinity, hi = -Infinity;
    for (const s of this.series.values()) {
      for (const p of s) {
        gMax = Math.max(gMax, p.g);
        for (const v of [p.best, p.mean]) {
          if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
        }
      }
    }
    if (!isFinite(lo)) { lo = 0; hi = 1; }
    if (hi === lo) { hi = lo + Math.abs(lo) * 0.01 + 1e-9; }
    const x = (g) => L + (W - L - R) * g / gMax;
    const y = (v) => T + (H - T - B) * (1 - (v - lo) / (hi - lo));
    ctx.strokeStyle = "#d0d5dd";
    ctx.fillStyle = "#667085";
    ctx.font = "11px sans-serif";
    ctx.strokeRect(L, T, W - L - R, H - T - B);
    ctx.fillText(hi.toPrecision(6), 4, T + 10);
    ctx.fillText(lo.toPrecision(6), 4, H - B);
    ctx.fillText("0", L, H - 12);
    ctx.fillText("generation " + gMax, W - R - 90, H - 12);
    for (const [island, s] of this.series) {
      for (const key of ["mean", "best"]) {
        ctx.beginPath();
        ctx.setLineDash(key === "mean" ? [2, 3] : []);
        ctx.strokeStyle = colour(island);
        ctx.lineWidth = key === "best" ? 2 : 1;
        let open = false;
        for (const p of s) {
          if (!Number.isFinite(p[key])) { open = false; continue; }
          if (open) ctx.lineTo(x(p.g), y(p[key])); else ctx.moveTo(x(p.g), y(p[key]));
          open = true;
        }
        ctx.stroke();
      }
    }
    ctx.setLineDash([]);
    c.dataset.points = String(this.count);
  }
}

// The best mesh on a canvas: one path of every triangle's edges, redrawn on
// zoom (wheel, around the cursor) and pan (drag); double-click fits it again.
// Triangles outside the view are skipped, so 100,000 points stay usable.
class MeshView {
  constructor(canvas, url) {
    this.canvas = canvas;
    this.url = url;
    this.busy = false;
    this.again = false;
    this.xy = null;
    this.tris = null;
    this.view = null;
    this.draws = 0;
    this.frame = 0;
    this.full = false;
    this.last = null;
    let drag = null;
    canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      if (!this.view) return;
      const k = Math.exp(-e.deltaY * 0.0015);
      const [mx, my] = this.mouse(e);
      this.view.tx = mx - (mx - this.view.tx) * k;
      this.view.ty = my - (my - this.view.ty) * k;
      this.view.s *= k;
      this.schedule();
    }, { passive: false });
    canvas.addEventListener("pointerdown", (e) => {
      drag = this.mouse(e);
      canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener("pointermove", (e) => {
      if (!drag || !this.view) return;
      const [mx, my] = this.mouse(e);
      this.view.tx += mx - drag[0];
      this.view.ty += my - drag[1];
      drag = [mx, my];
      this.schedule(true);
    });
    canvas.addEventListener("pointerup", () => {
      if (drag) this.schedule();
      drag = null;
    });
    canvas.addEventListener("dblclick", () => { this.fit(); this.schedule(); });
  }

  // One redraw per animation frame however many wheel or pointer events
  // arrive, so a large mesh never queues redraws behind the pointer. A pan
  // (`quick`) moves the last full drawing; the full one follows on release.
  schedule(quick) {
    this.full = this.full || !quick;
    if (this.frame) return;
    this.frame = requestAnimationFrame(() => {
      this.frame = 0;
      const full = this.full;
      this.full = false;
      this.draw(!full);
    });
  }

  mouse(e) {
    const r = this.canvas.getBoundingClientRect();
    return [(e.clientX - r.left) * this.canvas.width / r.width, (e.clientY - r.top) * this.canvas.height / r.height];
  }

  refresh() {
    if (this.busy) { this.again = true; return; }
    this.busy = true;
    fetch(this.url, { credentials: "same-origin" })
      .then((r) => (r.ok ? r.arrayBuffer() : null))
      .then((buf) => { if (buf) this.take(buf); })
      .catch(() => {})
      .finally(() => {
        this.busy = false;
        if (this.again) { this.again = false; this.refresh(); }
      });
  }

  take(buf) {
    const head = new DataView(buf, 0, 8);
    const n = head.getUint32(0, true), m = head.getUint32(4, true);
    if (buf.byteLength !== 8 + 16 * n + 12 * m) return;
    this.xy = new Float64Array(buf.slice(8, 8 + 16 * n));
    this.tris = new Uint32Array(buf.slice(8 + 16 * n));
    if (!this.view) this.fit();
    this.draw();
  }

  fit() {
    const xy = this.xy;
    if (!xy || xy.length < 2) return;
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (let i = 0; i < xy.length; i += 2) {
      x0 = Math.min(x0, xy[i]); x1 = Math.max(x1, xy[i]);
      y0 = Math.min(y0, xy[i + 1]); y1 = Math.max(y1, xy[i + 1]);
    }
    const W = this.canvas.width, H = this.canvas.height, pad = 12;
    const s = Math.min((W - 2 * pad) / Math.max(x1 - x0, 1e-300), (H - 2 * pad) / Math.max(y1 - y0, 1e-300));
    // y grows upwards in the plane, downwards on the canvas.
    this.view = { s, tx: (W - s * (x0 + x1)) / 2, ty: (H + s * (y0 + y1)) / 2 };
  }

  draw(quick) {
    const c = this.canvas, ctx = c.getContext("2d"), xy = this.xy, t = this.tris, v = this.view;
    ctx.clearRect(0, 0, c.width, c.height);
    if (!xy || !t || !v) return;
    const W = c.width, H = c.height;
    const last = this.last;
    if (quick && last && last.s === v.s) {
      ctx.drawImage(last.canvas, v.tx - last.tx, v.ty - last.ty);
      this.draws += 1;
      c.dataset.draws = String(this.draws);
      return;
    }
    ctx.strokeStyle = "#2457c5";
    ctx.lineWidth = t.length / 3 > 20000 ? 0.4 : 0.8;
    ctx.beginPath();
    let drawn = 0;
    for (let k = 0; k < t.length; k += 3) {
      const a = 2 * t[k], b = 2 * t[k + 1], d = 2 * t[k + 2];
      const ax = v.tx + v.s * xy[a], ay = v.ty - v.s * xy[a + 1];
      const bx = v.tx + v.s * xy[b], by = v.ty - v.s * xy[b + 1];
      const dx = v.tx + v.s * xy[d], dy = v.ty - v.s * xy[d + 1];
      if (Math.max(ax, bx, dx) < 0 || Math.min(ax, bx, dx) > W || Math.max(ay, by, dy) < 0 || Math.min(ay, by, dy) > H) continue;
      ctx.moveTo(ax, ay);
      ctx.lineTo(bx, by);
      ctx.lineTo(dx, dy);
      ctx.closePath();
      drawn += 1;
      // Stroked in batches: one path of 200,000 triangles is far slower
      // to rasterize than fifty of 4,096.
      if (drawn % 4096 === 0) {
        ctx.stroke();
        ctx.beginPath();
      }
    }
    ctx.stroke();
    // Kept for panning at this scale.
    if (!this.last) this.last = { canvas: document.createElement("canvas") };
    this.last.canvas.width = W;
    this.last.canvas.height = H;
    this.last.canvas.getContext("2d").drawImage(c, 0, 0);
    Object.assign(this.last, { s: v.s, tx: v.tx, ty: v.ty });
    this.draws += 1;
    c.dataset.triangles = String(t.length / 3);
    c.dataset.visible = String(drawn);
    c.dataset.draws = String(this.draws);
  }
}
