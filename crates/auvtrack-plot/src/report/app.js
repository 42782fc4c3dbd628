// Draws the charts of an auvtrack report from the JSON in #report-data.
// Every text from the data is set with textContent or drawn on a canvas
// with fillText (never parsed as HTML). uPlot draws the time series, the
// sorted metrics and the campaign scatter; the paths are drawn here.
"use strict";
(function () {
  var data = JSON.parse(document.getElementById("report-data").textContent);
  var cols = data.columns;
  var PALETTE = ["#1f5fbf", "#c4342d", "#2a9d3f", "#8e44ad", "#d98a00", "#138d90", "#6b4f2a", "#d6336c"];
  var GREY = "#777777";
  var END_COLOURS = { finished: "#2a9d3f", pitch_limit: "#d98a00", barrier_lost: "#c4342d", non_finite: "#8e44ad", interrupted: "#555555" };
  function colour(run) { return run === null || run === undefined ? GREY : PALETTE[run % PALETTE.length]; }
  function column(i, scale) {
    var c = cols[i];
    if (scale === 1) { return c; }
    return c.map(function (v) { return v === null ? null : scale * v; });
  }
  function el(tag, cls, text) {
    var e = document.createElement(tag);
    if (cls) { e.className = cls; }
    if (text !== undefined) { e.textContent = text; }
    return e;
  }

  // Linked time axes: zooming time in one chart zooms all of them.
  var timeCharts = [];
  var syncing = false;
  function linkX(u) {
    if (syncing) { return; }
    syncing = true;
    var min = u.scales.x.min, max = u.scales.x.max;
    timeCharts.forEach(function (o) {
      if (o !== u) { o.setScale("x", { min: min, max: max }); }
    });
    syncing = false;
  }
  var cursorSync = uPlot.sync("time");

  // Guides (horizontal) and markers (vertical, time charts only) drawn on the canvas.
  function overlay(guides, markers) {
    return function (u) {
      var ctx = u.ctx, b = u.bbox;
      ctx.save();
      ctx.lineWidth = 1;
      ctx.font = Math.round(11 * devicePixelRatio) + "px sans-serif";
      guides.forEach(function (g) {
        var y = u.valToPos(g.value, "y", true);
        if (y < b.top || y > b.top + b.height) { return; }
        ctx.strokeStyle = "#b03030";
        ctx.setLineDash([4 * devicePixelRatio, 4 * devicePixelRatio]);
        ctx.beginPath(); ctx.moveTo(b.left, y); ctx.lineTo(b.left + b.width, y); ctx.stroke();
        ctx.fillStyle = "#b03030";
        ctx.fillText(g.label, b.left + 4, y - 3);
      });
      markers.forEach(function (m, k) {
        var x = u.valToPos(m.t, "x", true);
        if (x < b.left || x > b.left + b.width) { return; }
        ctx.strokeStyle = m.kind === "end" ? "#c4342d" : "#7a5c00";
        ctx.setLineDash(m.kind === "end" ? [] : [2 * devicePixelRatio, 3 * devicePixelRatio]);
        ctx.beginPath(); ctx.moveTo(x, b.top); ctx.lineTo(x, b.top + b.height); ctx.stroke();
        ctx.fillStyle = ctx.strokeStyle;
        ctx.fillText(m.label, x + 3, b.top + (12 + 13 * (k % 3)) * devicePixelRatio);
      });
      ctx.restore();
    };
  }

  function guideRange(guides) {
    return function (u, min, max) {
      if (min === null || max === null) { return [0, 1]; }
      guides.forEach(function (g) { min = Math.min(min, g.value); max = Math.max(max, g.value); });
      if (min === max) { min -= 1; max += 1; }
      var pad = 0.05 * (max - min);
      return [min - pad, max + pad];
    };
  }

  function uplotChart(host, spec, time) {
    var xs = column(time ? spec.axis : spec.xcol, 1);
    var table = [xs];
    var series = [{ label: time ? "t [s]" : spec.x }];
    spec.series.forEach(function (s) {
      var values = column(s.col, s.scale);
      if (spec.log) { values = values.map(function (v) { return v !== null && v > 0 ? v : null; }); }
      table.push(values);
      var o = { label: s.label, stroke: colour(s.run), width: 1.5, spanGaps: false, points: { show: !time } };
      if (s.dash && time) { o.dash = [6, 4]; }
      if (!s.label) { o.label = "−kb(t)"; o.show = true; }
      if (!time && s.dash) { o.paths = function () { return null; }; o.points = { show: true, size: 8, fill: colour(s.run) }; }
      series.push(o);
    });
    var opts = {
      title: spec.title,
      width: Math.max(320, host.clientWidth),
      height: 260,
      series: series,
      scales: { x: { time: false }, y: spec.log ? { distr: 3 } : { range: guideRange(spec.guides) } },
      axes: [{ label: time ? "t [s]" : spec.x }, { label: spec.y, size: 70 }],
      legend: { live: true },
      cursor: time ? { sync: { key: cursorSync.key } } : {},
      hooks: {
        draw: [overlay(spec.guides, time ? data.markers : [])],
        setScale: time ? [function (u, key) { if (key === "x") { linkX(u); } }] : []
      }
    };
    var u = new uPlot(opts, table, host);
    if (time) { timeCharts.push(u); }
    return u;
  }

  function legend(host, items) {
    var box = el("div", "legend");
    items.forEach(function (it) {
      var item = el("span", "item");
      var sw = el("span", "swatch" + (it.dash ? " dashed" : ""));
      sw.style.borderColor = it.colour;
      item.appendChild(sw);
      item.appendChild(el("span", "", it.label));
      box.appendChild(item);
    });
    host.appendChild(box);
  }

  // The paths (x north, y east, z down; docs/model.md §2) on a 2-D canvas:
  // a rotatable 3-D view and the plane views. No library: a few thousand
  // line segments draw in milliseconds, where a WebGL scene took seconds to
  // set up on a software renderer.
  var AXES = ["x (north) [m]", "y (east) [m]", "z (depth, down) [m]"];
  var KEYS = ["x", "y", "z"];
  var pathViews = [];

  function finite(v) { return v !== null && v !== undefined && isFinite(v); }
  function shortNumber(v) { return String(Number(v.toPrecision(4))); }
  // Tick values: multiples of 1, 2 or 5 × 10^k, about `n` of them in [min, max].
  function ticks(min, max, n) {
    if (!(max > min)) { return [min]; }
    var raw = (max - min) / Math.max(1, n);
    var p = Math.pow(10, Math.floor(Math.log10(raw)));
    var m = raw / p;
    var step = p * (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10);
    var out = [];
    for (var k = Math.ceil(min / step - 1e-9); k * step <= max + 1e-9 * step; k++) {
      out.push(Number((k * step).toPrecision(12)));
    }
    return out;
  }

  // The coordinates of each path (arrays of the store; null where a run has no sample).
  function pathData(refs) {
    return refs.map(function (p) {
      return { label: p.label, colour: colour(p.run), dash: p.dash, c: [cols[p.x], cols[p.y], cols[p.z]] };
    });
  }
  function extent(paths, dim) {
    var lo = Infinity, hi = -Infinity;
    paths.forEach(function (p) {
      p.c[dim].forEach(function (v) { if (finite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); } });
    });
    if (!(hi >= lo)) { return [0, 1]; }
    if (hi === lo) { lo -= 0.5; hi += 0.5; }
    return [lo, hi];
  }

  // A canvas that fills its host's width; drawing is in CSS pixels.
  // `gestures`: drag(dx, dy) in pixels, zoom(factor, [px, py]), reset().
  function canvasView(host, height, draw, gestures) {
    var box = el("div", "pathview");
    var canvas = el("canvas");
    var readout = el("div", "readout", "\u00a0");
    box.appendChild(canvas);
    host.appendChild(box);
    host.appendChild(readout);
    var v = { canvas: canvas, ctx: canvas.getContext("2d"), w: 0, h: height, queued: false, mouse: null, drag: null };
    v.resize = function () {
      var dpr = window.devicePixelRatio || 1;
      v.w = Math.max(240, box.clientWidth);
      canvas.width = Math.round(v.w * dpr);
      canvas.height = Math.round(v.h * dpr);
      canvas.style.width = v.w + "px";
      canvas.style.height = v.h + "px";
      v.ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      v.draw();
    };
    v.draw = function () {
      var ctx = v.ctx;
      ctx.clearRect(0, 0, v.w, v.h);
      ctx.font = "11px sans-serif";
      ctx.lineCap = "round";
      ctx.lineJoin = "round";
      var near = draw(ctx, v);
      readout.textContent = near ? near.text : "\u00a0";
      if (near) {
        ctx.fillStyle = near.colour;
        ctx.beginPath(); ctx.arc(near.at[0], near.at[1], 4, 0, 2 * Math.PI); ctx.fill();
      }
    };
    v.redraw = function () {
      if (v.queued) { return; }
      v.queued = true;
      requestAnimationFrame(function () { v.queued = false; v.draw(); });
    };
    canvas.addEventListener("mousemove", function (e) {
      var r = canvas.getBoundingClientRect();
      v.mouse = [e.clientX - r.left, e.clientY - r.top];
      v.redraw();
    });
    canvas.addEventListener("mouseleave", function () { v.mouse = null; v.redraw(); });
    canvas.addEventListener("pointerdown", function (e) {
      v.drag = [e.clientX, e.clientY];
      canvas.setPointerCapture(e.pointerId);
    });
    canvas.addEventListener("pointermove", function (e) {
      if (!v.drag) { return; }
      gestures.drag(e.clientX - v.drag[0], e.clientY - v.drag[1]);
      v.drag = [e.clientX, e.clientY];
      v.redraw();
    });
    canvas.addEventListener("pointerup", function () { v.drag = null; v.redraw(); });
    canvas.addEventListener("wheel", function (e) {
      e.preventDefault();
      var r = canvas.getBoundingClientRect();
      gestures.zoom(Math.exp(-0.0015 * e.deltaY), [e.clientX - r.left, e.clientY - r.top]);
      v.redraw();
    }, { passive: false });
    canvas.addEventListener("dblclick", function () { gestures.reset(); v.redraw(); });
    pathViews.push(v);
    return v;
  }

  // Draw the paths through `project` (run index, sample → [px, py] or null);
  // returns the sample nearest the mouse (within 8 px) with its readout.
  function strokePaths(ctx, paths, project, mouse, describe) {
    var best = null, bestD = 64;
    paths.forEach(function (p) {
      ctx.strokeStyle = p.colour;
      ctx.lineWidth = p.dash ? 1.5 : 2;
      ctx.setLineDash(p.dash ? [6, 4] : []);
      ctx.beginPath();
      var pen = false, n = p.c[0].length;
      for (var k = 0; k < n; k++) {
        var q = project(p, k);
        if (!q) { pen = false; continue; }
        if (pen) { ctx.lineTo(q[0], q[1]); } else { ctx.moveTo(q[0], q[1]); pen = true; }
        if (mouse) {
          var dx = q[0] - mouse[0], dy = q[1] - mouse[1], d = dx * dx + dy * dy;
          if (d < bestD) { bestD = d; best = { p: p, k: k, at: q }; }
        }
      }
      ctx.stroke();
    });
    ctx.setLineDash([]);
    if (!best) { return null; }
    return { at: best.at, colour: best.p.colour, text: best.p.label + ": " + describe(best.p, best.k) };
  }

  // Text at (x, y), moved inside the canvas when it would stick out.
  function label(ctx, text, x, y, align, baseline, colourText) {
    var w = ctx.measureText(text).width, right = ctx.canvas.width / (window.devicePixelRatio || 1);
    var left = align === "right" ? x - w : align === "center" ? x - 0.5 * w : x;
    x += Math.max(0, 2 - left) - Math.max(0, left + w - (right - 2));
    ctx.fillStyle = colourText || "#333333";
    ctx.textAlign = align;
    ctx.textBaseline = baseline;
    ctx.fillText(text, x, y);
  }

  function describe3(p, k) {
    return KEYS.map(function (key, d) { return key + " = " + shortNumber(p.c[d][k]) + " m"; }).join(", ");
  }

  // The rotatable 3-D view: orthographic, equal metres on every axis, z
  // drawn downwards. Drag rotates, the wheel zooms, double-click resets.
  function path3d(host, spec) {
    var paths = pathData(spec.paths);
    var ext = [0, 1, 2].map(function (d) { return extent(paths, d); });
    var mid = ext.map(function (e) { return 0.5 * (e[0] + e[1]); });
    var radius = 0.5 * Math.sqrt(ext.reduce(function (s, e) { return s + (e[1] - e[0]) * (e[1] - e[0]); }, 0));
    var HOME = { az: -0.65, el: 0.5, zoom: 1 };
    var cam = { az: HOME.az, el: HOME.el, zoom: HOME.zoom };
    // Display frame: east right, north into the screen, up = −z.
    function screen(v, x, y, z) {
      var e = y - mid[1], nn = x - mid[0], up = mid[2] - z;
      var ca = Math.cos(cam.az), sa = Math.sin(cam.az), ce = Math.cos(cam.el), se = Math.sin(cam.el);
      var sx = e * ca - nn * sa;
      var depth = e * sa + nn * ca;
      var sy = depth * se + up * ce;
      var k = cam.zoom * 0.44 * Math.min(v.w, v.h) / radius;
      return [0.5 * v.w + k * sx, 0.5 * v.h - k * sy];
    }
    function corner(c) { return [ext[0][c[0]], ext[1][c[1]], ext[2][c[2]]]; }
    function draw(ctx, v) {
      var at = function (c) { return screen(v, c[0], c[1], c[2]); };
      var centre = at(mid);
      // The box and a grid on its bottom (deepest) face.
      ctx.strokeStyle = "#d0d0d0";
      ctx.lineWidth = 1;
      var deep = ext[2][1];
      [0, 1].forEach(function (d) {
        var o = 1 - d;
        ticks(ext[d][0], ext[d][1], 6).forEach(function (t) {
          var a = [0, 0, deep], b = [0, 0, deep];
          a[d] = t; b[d] = t; a[o] = ext[o][0]; b[o] = ext[o][1];
          var pa = at(a), pb = at(b);
          ctx.beginPath(); ctx.moveTo(pa[0], pa[1]); ctx.lineTo(pb[0], pb[1]); ctx.stroke();
        });
      });
      ctx.strokeStyle = "#9a9a9a";
      var edges = [[], [], []];
      for (var c = 0; c < 8; c++) {
        var bits = [c & 1, (c >> 1) & 1, (c >> 2) & 1];
        for (var d = 0; d < 3; d++) {
          if (bits[d]) { continue; }
          var other = bits.slice(); other[d] = 1;
          var a = corner(bits), b = corner(other), pa = at(a), pb = at(b);
          ctx.beginPath(); ctx.moveTo(pa[0], pa[1]); ctx.lineTo(pb[0], pb[1]); ctx.stroke();
          edges[d].push({ a: a, b: b, m: [0.5 * (pa[0] + pb[0]), 0.5 * (pa[1] + pb[1])] });
        }
      }
      // Ticks and titles on the lowest edge of x and y, the leftmost of z.
      edges.forEach(function (list, d) {
        var edge = list.reduce(function (best, e) {
          return (d === 2 ? e.m[0] < best.m[0] : e.m[1] > best.m[1]) ? e : best;
        });
        var ox = edge.m[0] - centre[0], oy = edge.m[1] - centre[1], len = Math.sqrt(ox * ox + oy * oy) || 1;
        ox /= len; oy /= len;
        var align = ox > 0.3 ? "left" : ox < -0.3 ? "right" : "center";
        var base = oy > 0.3 ? "top" : oy < -0.3 ? "bottom" : "middle";
        ticks(ext[d][0], ext[d][1], 5).forEach(function (t) {
          var p = edge.a.slice(); p[d] = t;
          var q = at(p);
          ctx.strokeStyle = "#666666";
          ctx.beginPath(); ctx.moveTo(q[0], q[1]); ctx.lineTo(q[0] + 5 * ox, q[1] + 5 * oy); ctx.stroke();
          label(ctx, shortNumber(t), q[0] + 8 * ox, q[1] + 8 * oy, align, base);
        });
        ctx.font = "bold 12px sans-serif";
        if (d === 2) {
          // Above the top of the vertical edge (beside it, it would cover the ticks).
          var top = at(edge.a.slice(0, 2).concat([ext[2][0]]));
          label(ctx, AXES[d], top[0], top[1] - 10, "center", "bottom", "#222222");
        } else {
          label(ctx, AXES[d], edge.m[0] + 34 * ox, edge.m[1] + 34 * oy, align, base, "#222222");
        }
        ctx.font = "11px sans-serif";
      });
      return strokePaths(ctx, paths, function (p, k) {
        var x = p.c[0][k], y = p.c[1][k], z = p.c[2][k];
        return finite(x) && finite(y) && finite(z) ? at([x, y, z]) : null;
      }, v.drag ? null : v.mouse, describe3);
    }
    var v = canvasView(host, 460, draw, {
      drag: function (dx, dy) {
        cam.az -= 0.01 * dx;
        cam.el = Math.max(-Math.PI / 2, Math.min(Math.PI / 2, cam.el + 0.01 * dy));
      },
      zoom: function (f) { cam.zoom = Math.max(0.2, Math.min(50, cam.zoom * f)); },
      reset: function () { cam.az = HOME.az; cam.el = HOME.el; cam.zoom = HOME.zoom; }
    });
    v.canvas.classList.add("rotatable");
    v.resize();
    legend(host, paths);
  }

  // A plane view (coordinates spec.dims, equal metres on both axes; z
  // grows downwards). The wheel zooms about the mouse, drag pans,
  // double-click resets.
  function plane(host, spec) {
    host.appendChild(el("div", "charttitle", spec.title));
    var paths = pathData(spec.paths);
    var dh = spec.dims[0], dv = spec.dims[1];
    var eh = extent(paths, dh), ev = extent(paths, dv);
    var down = dv === 2 ? 1 : -1;
    var M = { l: 58, r: 12, t: 8, b: 42 };
    var home = null, cam = null;
    function fit(v) {
      var w = v.w - M.l - M.r, h = v.h - M.t - M.b;
      var k = 0.95 * Math.min(w / (eh[1] - eh[0]), h / (ev[1] - ev[0]));
      return { ch: 0.5 * (eh[0] + eh[1]), cv: 0.5 * (ev[0] + ev[1]), k: k };
    }
    function at(v, a, b) {
      return [M.l + 0.5 * (v.w - M.l - M.r) + (a - cam.ch) * cam.k, M.t + 0.5 * (v.h - M.t - M.b) + down * (b - cam.cv) * cam.k];
    }
    function inverse(v, q) {
      return [cam.ch + (q[0] - M.l - 0.5 * (v.w - M.l - M.r)) / cam.k, cam.cv + down * (q[1] - M.t - 0.5 * (v.h - M.t - M.b)) / cam.k];
    }
    function draw(ctx, v) {
      if (!cam) { home = fit(v); cam = { ch: home.ch, cv: home.cv, k: home.k }; }
      var w = v.w - M.l - M.r, h = v.h - M.t - M.b;
      var lo = inverse(v, [M.l, M.t + h]), hi = inverse(v, [M.l + w, M.t]);
      var vmin = Math.min(lo[1], hi[1]), vmax = Math.max(lo[1], hi[1]);
      ctx.lineWidth = 1;
      ticks(lo[0], hi[0], Math.max(2, w / 90)).forEach(function (t) {
        var x = at(v, t, 0)[0];
        ctx.strokeStyle = "#e3e3e3";
        ctx.beginPath(); ctx.moveTo(x, M.t); ctx.lineTo(x, M.t + h); ctx.stroke();
        label(ctx, shortNumber(t), x, M.t + h + 5, "center", "top");
      });
      ticks(vmin, vmax, Math.max(2, h / 60)).forEach(function (t) {
        var y = at(v, 0, t)[1];
        ctx.strokeStyle = "#e3e3e3";
        ctx.beginPath(); ctx.moveTo(M.l, y); ctx.lineTo(M.l + w, y); ctx.stroke();
        label(ctx, shortNumber(t), M.l - 6, y, "right", "middle");
      });
      ctx.strokeStyle = "#888888";
      ctx.strokeRect(M.l, M.t, w, h);
      ctx.font = "bold 12px sans-serif";
      label(ctx, AXES[dh], M.l + 0.5 * w, v.h - 4, "center", "bottom", "#222222");
      ctx.save();
      ctx.translate(12, M.t + 0.5 * h);
      ctx.rotate(-Math.PI / 2);
      label(ctx, AXES[dv], 0, 0, "center", "middle", "#222222");
      ctx.restore();
      ctx.font = "11px sans-serif";
      ctx.save();
      ctx.beginPath(); ctx.rect(M.l, M.t, w, h); ctx.clip();
      var near = strokePaths(ctx, paths, function (p, k) {
        var a = p.c[dh][k], b = p.c[dv][k];
        return finite(a) && finite(b) ? at(v, a, b) : null;
      }, v.drag ? null : v.mouse, function (p, k) {
        return KEYS[dh] + " = " + shortNumber(p.c[dh][k]) + " m, " + KEYS[dv] + " = " + shortNumber(p.c[dv][k]) + " m";
      });
      ctx.restore();
      return near;
    }
    var v = canvasView(host, 420, draw, {
      drag: function (dx, dy) {
        cam.ch -= dx / cam.k;
        cam.cv -= down * dy / cam.k;
      },
      // About the point under the mouse: it stays where it is.
      zoom: function (f, q) {
        var before = inverse(v, q);
        cam.k = Math.max(0.05 * home.k, Math.min(500 * home.k, cam.k * f));
        var after = inverse(v, q);
        cam.ch += before[0] - after[0];
        cam.cv += before[1] - after[1];
      },
      reset: function () { cam = { ch: home.ch, cv: home.cv, k: home.k }; }
    });
    v.resize();
    legend(host, paths);
  }

  // A campaign's draws (uPlot, points only): the chosen parameter against
  // the chosen outcome, one series per controller and end reason.
  function scatter(host, spec) {
    host.appendChild(el("div", "charttitle", spec.title));
    var controls = el("div", "controls");
    function select(name, options, initial) {
      var text = el("label", "", name + " ");
      var s = el("select");
      options.forEach(function (o, i) {
        var opt = el("option", "", o[0]);
        opt.value = String(i);
        s.appendChild(opt);
      });
      s.value = String(initial);
      text.appendChild(s);
      controls.appendChild(text);
      return s;
    }
    var firstInitial = 0;
    spec.params.forEach(function (p, i) { if (p[0] === "initial.x") { firstInitial = i; } });
    var px = select("parameter", spec.params, firstInitial);
    var py = select("outcome", spec.outcomes, 0);
    host.appendChild(controls);
    var plot = el("div", "plot");
    host.appendChild(plot);
    var ctrls = [], ends = [];
    spec.controller.forEach(function (c) { if (ctrls.indexOf(c) < 0) { ctrls.push(c); } });
    spec.end.forEach(function (e) { if (ends.indexOf(e) < 0) { ends.push(e); } });
    // One legend entry per (controller, end) pair that occurs.
    var items = [];
    ctrls.forEach(function (c, ci) {
      ends.forEach(function (e) {
        var occurs = spec.controller.some(function (ck, i) { return ck === c && spec.end[i] === e; });
        if (!occurs) { return; }
        items.push({ label: c + ": " + e + (ci === 0 ? " (○)" : " (●)"), colour: END_COLOURS[e] || GREY, open: ci === 0, c: c, e: e });
      });
    });
    var u = null;
    function draw() {
      var param = spec.params[Number(px.value)], outcome = spec.outcomes[Number(py.value)];
      var xs = cols[param[1]], ys = cols[outcome[1]];
      var order = [];
      xs.forEach(function (x, i) { if (finite(x)) { order.push(i); } });
      order.sort(function (a, b) { return xs[a] - xs[b]; });
      var table = [order.map(function (i) { return xs[i]; })];
      var series = [{ label: param[0] }];
      items.forEach(function (it) {
        table.push(order.map(function (i) {
          return spec.controller[i] === it.c && spec.end[i] === it.e && finite(ys[i]) ? ys[i] : null;
        }));
        series.push({
          label: it.label, stroke: it.colour, paths: function () { return null; },
          points: { show: true, size: 8, width: 1.5, stroke: it.colour, fill: it.open ? "#ffffff" : it.colour }
        });
      });
      if (u) { u.destroy(); }
      u = new uPlot({
        width: Math.max(320, host.clientWidth), height: 380, series: series,
        scales: { x: { time: false, range: guideRange([]) }, y: { range: guideRange([]) } },
        axes: [{ label: param[0] }, { label: outcome[0], size: 70 }],
        legend: { live: true }
      }, table, plot);
    }
    px.addEventListener("change", draw);
    py.addEventListener("change", draw);
    draw();
  }

  var errors = [];
  var timings = [];
  var started = performance.now();
  data.charts.forEach(function (spec, i) {
    var host = document.getElementById("chart-" + i);
    if (!host) { return; }
    var t0 = performance.now();
    try {
      if (spec.kind === "time") { uplotChart(host, spec, true); }
      else if (spec.kind === "xy") { uplotChart(host, spec, false); }
      else if (spec.kind === "path3d") { path3d(host, spec); }
      else if (spec.kind === "plane") { plane(host, spec); }
      else if (spec.kind === "scatter") { scatter(host, spec); }
    } catch (e) {
      errors.push(e);
      host.appendChild(el("p", "error", "this chart could not be drawn: " + e));
    }
    timings.push([spec.kind, Math.round(performance.now() - t0)]);
  });
  // How long drawing took (read by the browser test).
  window.auvtrackTimings = { started: Math.round(started), charts: timings };
  // The time range each time chart shows (read by the browser test).
  window.auvtrackTimeRanges = function () {
    return timeCharts.map(function (u) { return [u.scales.x.min, u.scales.x.max]; });
  };

  window.addEventListener("resize", function () {
    timeCharts.forEach(function (u) {
      var w = Math.max(320, u.root.parentNode.clientWidth);
      u.setSize({ width: w, height: 260 });
    });
    pathViews.forEach(function (v) { v.resize(); });
  });

  Array.prototype.forEach.call(document.querySelectorAll("button.copy"), function (b) {
    b.addEventListener("click", function () {
      var text = document.getElementById(b.getAttribute("data-target")).textContent;
      var done = function () { b.textContent = "copied"; };
      if (navigator.clipboard && navigator.clipboard.writeText) {
        navigator.clipboard.writeText(text).then(done, function () {});
      }
    });
  });
  Array.prototype.forEach.call(document.querySelectorAll("button.reset"), function (b) {
    b.addEventListener("click", function () {
      syncing = true;
      timeCharts.forEach(function (u) {
        var xs = u.data[0];
        u.setScale("x", { min: xs[0], max: xs[xs.length - 1] });
      });
      syncing = false;
    });
  });
  // Drawn: uPlot draws its charts in microtasks queued as they were made,
  // so this one runs after the last of them.
  Promise.resolve().then(function () {
    performance.mark("auvtrack-drawn");
    var drawn = performance.now();
    window.auvtrackTimings.drawn = Math.round(drawn);
    document.body.setAttribute("data-drawn-ms", String(Math.round(drawn)));
    document.body.setAttribute("data-drawn", errors.length ? "with-errors" : "yes");
    // The next frame: the drawn page has been handed to the compositor.
    requestAnimationFrame(function () {
      window.auvtrackTimings.frame = Math.round(performance.now());
    });
  });
  if (errors.length) { throw errors[0]; }
})();
