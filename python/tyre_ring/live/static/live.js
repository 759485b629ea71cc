// tyre-ring live: draw the ring the server steps, send the clicks and sliders. Plain JS, no build.
"use strict";
(() => {
  const $ = (id) => document.getElementById(id);
  const canvas = $("stage");
  const ctx = canvas.getContext("2d");
  const TWO_PI = 2 * Math.PI;
  const SPEED_MAX_KMH = 300;

  let session = null;
  let info = null;
  let last = null; // the last frame from the server
  let queue = []; // commands since the last frame request
  let inFlight = false;
  let lastRequest = null;
  let peak = 1e-6; // the displacement the exaggeration is scaled to, m (decays slowly)
  let frames = 0;
  let lastHalfDelayMs = null;
  let fps = 0;
  let fpsCount = 0;
  let fpsSince = performance.now();
  const shown = [];

  // ---- talking to the server ----------------------------------------------------------------
  // every POST carries the server's token (it wrote it into this page): a foreign page has neither
  const TOKEN = document.querySelector('meta[name="tyre-ring-token"]').content;
  const HEADERS = { "Content-Type": "application/json", "X-Tyre-Ring-Token": TOKEN };

  async function post(path, body) {
    const r = await fetch(path, { method: "POST", headers: HEADERS, body: JSON.stringify(body) });
    const data = await r.json();
    if (!r.ok) {
      const e = new Error(data.error || r.statusText);
      e.status = r.status;
      throw e;
    }
    return data;
  }

  async function open() {
    try {
      const data = await post("/api/session", {});
      session = data.session;
      lastRequest = null;
      applyInfo(data.info);
      show(data);
    } catch (e) {
      message("error", `cannot open a session: ${e.message}`);
      setTimeout(open, 2000);
    }
  }

  // commands of one kind that only the latest counts (a dragged slider) replace each other
  function command(c) {
    const key = c.action === "param" ? `param:${c.name}` : c.action;
    if (["speed", "param", "time_scale", "view", "load_mode"].includes(c.action)) {
      queue = queue.filter((q) => (q.action === "param" ? `param:${q.name}` : q.action) !== key);
    }
    queue.push(c);
  }

  function tick(now) {
    requestAnimationFrame(tick);
    if (!session || inFlight) return;
    const wall = lastRequest === null ? 0 : (now - lastRequest) / 1000;
    lastRequest = now;
    inFlight = true;
    const commands = queue;
    queue = [];
    post("/api/frame", { session, wall_s: wall, commands, version: info ? info.version : -1 })
      .then((data) => {
        if (data.info) applyInfo(data.info);
        show(data);
      })
      .catch((e) => {
        if (e.status === 404) {
          session = null;
          open();
        } else {
          message("error", e.message);
        }
      })
      .finally(() => {
        inFlight = false;
      });
  }

  // ---- read-outs ----------------------------------------------------------------------------
  function message(level, text) {
    shown.push({ level, text });
    const box = $("messages");
    const div = document.createElement("div");
    div.className = level;
    div.textContent = text;
    box.prepend(div);
    while (box.children.length > 5) box.lastChild.remove();
  }

  function scaleText(s) {
    return s >= 1 ? "real time" : `slow motion ×1/${Math.round(1 / s)}`;
  }

  function applyInfo(i) {
    info = i;
    $("tyre-name").textContent = `${i.name}, ${i.n_elements} elements, D = ${i.diameter_m} m`;
    const body = $("table1").tBodies[0];
    body.innerHTML = "";
    for (const r of i.table) {
      const tr = body.insertRow();
      tr.dataset.order = r.order;
      for (const v of [r.order, r.frequency_hz.toFixed(1), (100 * r.damping_ratio).toFixed(2), r.wave_speed_kmh.toFixed(1)]) {
        tr.insertCell().textContent = v;
      }
    }
    const crit = i.critical_speed_kmh;
    const at = `${Math.min(100, (100 * crit) / SPEED_MAX_KMH)}%`;
    $("critical").style.left = at;
    $("critical-label").style.left = at;
    $("critical-label").textContent = `critical ${crit.toFixed(0)} km/h`;
    const c = i.controls;
    $("s_f-out").textContent = `${i.s_f_per_mass.toExponential(3)} s⁻² ×${c.s_f_scale.toFixed(2)}`;
    $("s_n-out").textContent = `${i.s_n_per_mass.toExponential(3)} s⁻² ×${c.s_n_scale.toFixed(2)}`;
    $("damping-out").textContent = `×${c.damping_scale.toFixed(1)}`;
    $("pressure-out").textContent = `${c.pressure_bar.toFixed(1)} bar`;
    for (const [id, key] of [["s_f_scale", "s_f_scale"], ["s_n_scale", "s_n_scale"], ["damping_scale", "damping_scale"], ["pressure_bar", "pressure_bar"]]) {
      if (document.activeElement !== $(id)) $(id).value = c[key];
    }
    $("step-info").textContent = `${i.integrator}, dt = ${(i.dt_s * 1e6).toFixed(1)} µs (stable below ${(i.stability_limit_s * 1e6).toFixed(1)} µs)`;
    const select = $("mode-order");
    if (!select.options.length) {
      for (let k = 0; k <= 12; k++) select.add(new Option(`${k}`, `${k}`, k === 4, k === 4));
    }
  }

  function show(f) {
    last = f;
    frames += 1;
    fpsCount += 1;
    const now = performance.now();
    if (now - fpsSince >= 1000) {
      fps = (1000 * fpsCount) / (now - fpsSince);
      fpsCount = 0;
      fpsSince = now;
      $("fps").textContent = `${fps.toFixed(0)} frames/s`;
    }
    for (const m of f.messages || []) message(m.level, m.text);
    $("clock").textContent = `t = ${(f.t_s * 1e3).toFixed(1)} ms simulated · ${scaleText(f.time_scale)}`;
    $("scale-out").textContent = scaleText(f.time_scale);
    $("speed-out").textContent = `${f.speed_kmh.toFixed(0)} km/h`;
    if (document.activeElement !== $("speed")) $("speed").value = f.speed_kmh;
    const fr = f.front;
    if (!fr) {
      $("timer").textContent = "click the ring to hit it";
    } else if (!fr.at_rest) {
      $("timer").textContent = `hit at element ${fr.element}: the ring was moving, so the timer cannot see the front (reset, then hit)`;
    } else if (fr.half_delay_ms === null) {
      $("timer").textContent = `hit at element ${fr.element} ${(fr.since_s * 1e3).toFixed(1)} ms ago: the fronts are on their way`;
    } else {
      lastHalfDelayMs = fr.half_delay_ms;
      $("timer").textContent = `opposite point after T = ${fr.half_delay_ms.toFixed(1)} ms · πD/(2T) = ${fr.half_delay_speed_kmh.toFixed(0)} km/h`;
    }
    const w = f.wave;
    for (const tr of $("table1").tBodies[0].rows) {
      tr.classList.toggle("dominant", !!w && Number(tr.dataset.order) === w.dominant_order);
    }
    if (w) {
      $("wave").innerHTML = `dominant order ${w.dominant_order} · ` +
        (w.standing ? `<span class="standing">a standing wave stands</span>` : "no standing wave");
    } else {
      $("wave").textContent = "not rolling";
    }
    draw(f);
  }

  // ---- the picture --------------------------------------------------------------------------
  function geometry(f) {
    const size = canvas.width;
    const view = f.view;
    const rot = view === "load" && f.road ? f.road.angle : 0;
    return { cx: size / 2, cy: size / 2 - 20, rpx: 0.33 * size, radius: info.diameter_m / 2, rot };
  }

  // α is the angle from the bottom of the screen, positive toward the right (ahead of the road)
  function at(g, alpha, r) {
    return [g.cx + r * Math.sin(alpha), g.cy + r * Math.cos(alpha)];
  }

  function draw(f) {
    if (!info) return;
    const g = geometry(f);
    const x = f.x_m;
    const n = x.length;
    let big = 0;
    for (const v of x) big = Math.max(big, Math.abs(v));
    if (f.road) big = Math.max(big, f.road.depth_m);
    peak = Math.max(big, 0.995 * peak, 1e-7);
    const ex = Math.min(1e5, Math.max(1, (0.12 * g.radius) / peak));
    const r = (v) => g.rpx * (1 + (ex * v) / g.radius);
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    // the rim and the springs to it
    const rim = 0.62 * g.rpx;
    ctx.strokeStyle = "#c7ced6";
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (let i = 0; i < n; i++) {
      const a = (TWO_PI * i) / n - g.rot;
      const [x0, y0] = at(g, a, rim);
      const [x1, y1] = at(g, a, r(x[i]));
      ctx.moveTo(x0, y0);
      ctx.lineTo(x1, y1);
    }
    ctx.stroke();
    ctx.fillStyle = "#e6e9ed";
    ctx.strokeStyle = "#8a949f";
    ctx.lineWidth = 6;
    ctx.beginPath();
    ctx.arc(g.cx, g.cy, rim, 0, TWO_PI);
    ctx.fill();
    ctx.stroke();
    ctx.fillStyle = "#8a949f";
    ctx.beginPath();
    ctx.arc(g.cx, g.cy, 0.12 * g.rpx, 0, TWO_PI);
    ctx.fill();
    // the undeformed tread, dashed
    ctx.setLineDash([4, 6]);
    ctx.strokeStyle = "#b0b8c1";
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.arc(g.cx, g.cy, g.rpx, 0, TWO_PI);
    ctx.stroke();
    ctx.setLineDash([]);
    // the road: a line R − δ from the centre, across the contact direction
    if (f.road) {
      const phi = f.view === "load" ? 0 : f.road.angle;
      const d = g.rpx * (1 - (ex * f.road.depth_m) / g.radius);
      const [px, py] = at(g, phi, d);
      const tx = Math.cos(phi);
      const ty = -Math.sin(phi);
      const len = 1.3 * g.rpx;
      ctx.strokeStyle = "#5b6470";
      ctx.lineWidth = 4;
      ctx.beginPath();
      ctx.moveTo(px - len * tx, py - len * ty);
      ctx.lineTo(px + len * tx, py + len * ty);
      ctx.stroke();
      if (f.view === "load") {
        ctx.fillStyle = "#5b6470";
        ctx.font = "13px system-ui";
        ctx.textAlign = "center";
        ctx.fillText("behind", g.cx - 0.9 * g.rpx, py + 22);
        ctx.fillText(`ahead → ${f.speed_kmh.toFixed(0)} km/h`, g.cx + 0.9 * g.rpx, py + 22);
      }
    }
    // the tread: the elements joined round the ring
    ctx.strokeStyle = "#1d2733";
    ctx.lineWidth = 2.5;
    ctx.beginPath();
    for (let i = 0; i <= n; i++) {
      const k = i % n;
      const [px, py] = at(g, (TWO_PI * k) / n - g.rot, r(x[k]));
      if (i === 0) ctx.moveTo(px, py);
      else ctx.lineTo(px, py);
    }
    ctx.stroke();
    for (let i = 0; i < n; i++) {
      const [px, py] = at(g, (TWO_PI * i) / n - g.rot, r(x[i]));
      const hit = f.front && f.front.element === i;
      ctx.fillStyle = i === 0 ? "#c0392b" : hit ? "#e67e22" : "#1d2733";
      ctx.beginPath();
      ctx.arc(px, py, i === 0 || hit ? 5 : 2.5, 0, TWO_PI);
      ctx.fill();
    }
    ctx.fillStyle = "#667085";
    ctx.font = "13px system-ui";
    ctx.textAlign = "left";
    ctx.fillText(`radial displacement ×${ex >= 100 ? ex.toFixed(0) : ex.toFixed(1)}`, 10, canvas.height - 12);
    ctx.textAlign = "right";
    ctx.fillText("red: element 0", canvas.width - 10, canvas.height - 12);
  }

  // ---- controls -----------------------------------------------------------------------------
  canvas.addEventListener("click", (ev) => {
    if (!last || !info) return;
    const box = canvas.getBoundingClientRect();
    const px = ((ev.clientX - box.left) * canvas.width) / box.width;
    const py = ((ev.clientY - box.top) * canvas.height) / box.height;
    const g = geometry(last);
    const dx = px - g.cx;
    const dy = py - g.cy;
    const dist = Math.hypot(dx, dy);
    if (dist < 0.5 * g.rpx || dist > 1.5 * g.rpx) return;
    const theta = Math.atan2(dx, dy) + g.rot;
    const n = info.n_elements;
    const element = ((Math.round((theta / TWO_PI) * n) % n) + n) % n;
    command({ action: "hit", element });
  });
  $("start-mode").addEventListener("click", () => command({ action: "mode", order: Number($("mode-order").value) }));
  $("reset").addEventListener("click", () => command({ action: "reset" }));
  $("speed").addEventListener("input", (ev) => command({ action: "speed", kmh: Number(ev.target.value) }));
  $("view").addEventListener("change", (ev) => command({ action: "view", view: ev.target.value }));
  $("load-mode").addEventListener("change", (ev) => command({ action: "load_mode", mode: ev.target.value }));
  for (const name of ["s_f_scale", "s_n_scale", "damping_scale", "pressure_bar"]) {
    $(name).addEventListener("input", (ev) => command({ action: "param", name, value: Number(ev.target.value) }));
  }
  $("time-scale").addEventListener("input", (ev) => command({ action: "time_scale", scale: 10 ** Number(ev.target.value) }));
  window.addEventListener("pagehide", () => {
    // a keep-alive fetch outlives the page, as a beacon does, and can carry the token
    if (session) fetch("/api/close", { method: "POST", headers: HEADERS, body: JSON.stringify({ session }), keepalive: true });
  });

  // ---- the test hook: drive the page without hunting pixels ---------------------------------
  window.tyreRingLive = {
    get frames() { return frames; },
    get fps() { return fps; },
    get lastHalfDelayMs() { return lastHalfDelayMs; },
    get lastFrame() { return last; },
    get info() { return info; },
    get messages() { return shown.slice(); },
    hit(element) { command({ action: "hit", element }); },
    startMode(order) { command({ action: "mode", order }); },
    setSpeedKmh(kmh) { command({ action: "speed", kmh }); },
    setParam(name, value) { command({ action: "param", name, value }); },
    setTimeScale(scale) { command({ action: "time_scale", scale }); },
    setView(view) { command({ action: "view", view }); },
    setLoadMode(mode) { command({ action: "load_mode", mode }); },
    reset() { command({ action: "reset" }); },
    command,
  };

  open();
  requestAnimationFrame(tick);
})();
