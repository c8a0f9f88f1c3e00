// The 3D view of a report (report::viewer): stick figures of the markers of every track in the
// embedded JSON, over a ground grid and the scene's boxes, drawn on a 2D canvas with a
// perspective projection; play/pause, a frame slider, drag to orbit. No network, no library.
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("viewer-data").textContent);
  const canvas = document.getElementById("viewer-canvas");
  const context = canvas.getContext("2d");
  const slider = document.getElementById("viewer-frame");
  const button = document.getElementById("viewer-play");
  const label = document.getElementById("viewer-time");
  const frames = data.times_s.length;
  slider.max = String(Math.max(frames - 1, 0));

  // The orbit target and distance from the first track's extent (m).
  const first = data.tracks[0].frames;
  let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const frame of first) {
    for (let i = 0; i < frame.length; i += 3) {
      for (let a = 0; a < 3; a++) {
        lo[a] = Math.min(lo[a], frame[i + a] / 1000);
        hi[a] = Math.max(hi[a], frame[i + a] / 1000);
      }
    }
  }
  const target = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2];
  const extent = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1.5);
  const view = { azimuth: -0.9, elevation: 0.35, distance: 1.1 * extent + 1.8 };

  // World (z up) to canvas pixels; null behind the camera.
  function project(p) {
    const ca = Math.cos(view.azimuth), sa = Math.sin(view.azimuth);
    const ce = Math.cos(view.elevation), se = Math.sin(view.elevation);
    const d = [p[0] - target[0], p[1] - target[1], p[2] - target[2]];
    const right = -sa * d[0] + ca * d[1];
    const along = ca * d[0] + sa * d[1];
    const up = -se * along + ce * d[2];
    const depth = view.distance - (ce * along + se * d[2]);
    if (depth < 0.1) return null;
    const f = 1.6 * canvas.height;
    return [canvas.width / 2 + f * right / depth, canvas.height / 2 - f * up / depth];
  }

  function line(a, b) {
    const pa = project(a), pb = project(b);
    if (!pa || !pb) return;
    context.beginPath();
    context.moveTo(pa[0], pa[1]);
    context.lineTo(pb[0], pb[1]);
    context.stroke();
  }

  function drawGround() {
    const h = data.scene.ground.height_m;
    const x0 = Math.floor(lo[0]) - 1, x1 = Math.ceil(hi[0]) + 1;
    const y0 = Math.floor(lo[1]) - 1, y1 = Math.ceil(hi[1]) + 1;
    context.strokeStyle = "#c8c8c8";
    context.lineWidth = 1;
    for (let x = x0; x <= x1; x++) line([x, y0, h], [x, y1, h]);
    for (let y = y0; y <= y1; y++) line([x0, y, h], [x1, y, h]);
    context.strokeStyle = "#8a8a8a";
    for (const box of data.scene.boxes) {
      const [cx, cy, cz] = box.center_m, [hx, hy, hz] = box.half_extents_m;
      const c = Math.cos(box.yaw_rad || 0), s = Math.sin(box.yaw_rad || 0);
      const corner = (i) => {
        const x = (i & 1 ? hx : -hx), y = (i & 2 ? hy : -hy), z = (i & 4 ? hz : -hz);
        return [cx + c * x - s * y, cy + s * x + c * y, cz + z];
      };
      for (let i = 0; i < 8; i++) {
        for (const bit of [1, 2, 4]) if (!(i & bit)) line(corner(i), corner(i | bit));
      }
    }
  }

  function drawFigure(track, f) {
    const m = track.frames[Math.min(f, track.frames.length - 1)];
    const p = (i) => [m[3 * i] / 1000, m[3 * i + 1] / 1000, m[3 * i + 2] / 1000];
    context.strokeStyle = track.colour;
    context.fillStyle = track.colour;
    context.lineWidth = 3;
    for (const [a, b] of data.bones) line(p(a), p(b));
    for (let i = 0; i < m.length / 3; i++) {
      const q = project(p(i));
      if (q) {
        context.beginPath();
        context.arc(q[0], q[1], 3, 0, 2 * Math.PI);
        context.fill();
      }
    }
  }

  function draw() {
    const f = Number(slider.value);
    context.fillStyle = "#ffffff";
    context.fillRect(0, 0, canvas.width, canvas.height);
    drawGround();
    // The estimate (the first track) last, on top.
    for (const track of data.tracks.slice().reverse()) drawFigure(track, f);
    context.font = "13px sans-serif";
    data.tracks.forEach((track, i) => {
      context.fillStyle = track.colour;
      context.fillText(track.name, 10, 20 + 18 * i);
    });
    label.textContent = "frame " + f + ", " + (data.times_s[f] || 0).toFixed(2) + " s";
  }

  let playing = true, last = null;
  function tick(now) {
    if (playing && frames > 1) {
      if (last !== null && (now - last) / 1000 >= data.times_s[1] - data.times_s[0]) {
        slider.value = String((Number(slider.value) + 1) % frames);
        last = now;
        draw();
      } else if (last === null) {
        last = now;
      }
    }
    window.requestAnimationFrame(tick);
  }
  button.addEventListener("click", () => {
    playing = !playing;
    last = null;
    button.textContent = playing ? "pause" : "play";
  });
  slider.addEventListener("input", draw);
  let drag = null;
  canvas.addEventListener("pointerdown", (e) => { drag = [e.clientX, e.clientY]; });
  window.addEventListener("pointerup", () => { drag = null; });
  canvas.addEventListener("pointermove", (e) => {
    if (!drag) return;
    view.azimuth -= (e.clientX - drag[0]) * 0.01;
    view.elevation = Math.max(-0.2, Math.min(1.5, view.elevation + (e.clientY - drag[1]) * 0.01));
    drag = [e.clientX, e.clientY];
    draw();
  });
  draw();
  window.requestAnimationFrame(tick);
})();
