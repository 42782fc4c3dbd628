// Draws the charts of an auvtrack report from the JSON in #report-data.
// Every text from the data is set with textContent (never parsed as HTML);
// plotly is given no text from the data at all (legends are drawn here).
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

  var PLOTLY_CONFIG = { displaylogo: false, responsive: true, modeBarButtonsToRemove: ["toImage"] };
  var AXES = ["x (north) [m]", "y (east) [m]", "z (depth, down) [m]"];

  function path3d(host, spec) {
    var plot = el("div", "plot");
    host.appendChild(plot);
    var traces = spec.paths.map(function (p) {
      return {
        type: "scatter3d", mode: "lines", hoverinfo: "x+y+z",
        x: cols[p.x], y: cols[p.y], z: cols[p.z],
        line: { color: colour(p.run), width: p.dash ? 3 : 4, dash: p.dash ? "dash" : "solid" }
      };
    });
    pending.push(Plotly.newPlot(plot, traces, {
      showlegend: false, height: 460, margin: { l: 0, r: 0, t: 10, b: 0 },
      scene: {
        aspectmode: "data",
        xaxis: { title: { text: AXES[0] } }, yaxis: { title: { text: AXES[1] } },
        zaxis: { title: { text: AXES[2] }, autorange: "reversed" }
      }
    }, PLOTLY_CONFIG));
    legend(host, spec.paths.map(function (p) { return { label: p.label, colour: colour(p.run), dash: p.dash }; }));
  }

  function plane(host, spec) {
    host.appendChild(el("div", "charttitle", spec.title));
    var plot = el("div", "plot");
    host.appendChild(plot);
    var d = spec.dims;
    var keys = ["x", "y", "z"];
    var traces = spec.paths.map(function (p) {
      return {
        type: "scatter", mode: "lines", hoverinfo: "x+y",
        x: cols[p[keys[d[0]]]], y: cols[p[keys[d[1]]]],
        line: { color: colour(p.run), width: p.dash ? 1.5 : 2, dash: p.dash ? "dash" : "solid" }
      };
    });
    var yaxis = { title: { text: AXES[d[1]] }, scaleanchor: "x", scaleratio: 1 };
    if (d[1] === 2) { yaxis.autorange = "reversed"; }
    pending.push(Plotly.newPlot(plot, traces, {
      showlegend: false, height: 420, margin: { l: 60, r: 10, t: 10, b: 50 },
      xaxis: { title: { text: AXES[d[0]] } }, yaxis: yaxis
    }, PLOTLY_CONFIG));
    legend(host, spec.paths.map(function (p) { return { label: p.label, colour: colour(p.run), dash: p.dash }; }));
  }

  function scatter(host, spec) {
    host.appendChild(el("div", "charttitle", spec.title));
    var controls = el("div", "controls");
    function select(name, options, initial) {
      var label = el("label", "", name + " ");
      var s = el("select");
      options.forEach(function (o, i) {
        var opt = el("option", "", o[0]);
        opt.value = String(i);
        s.appendChild(opt);
      });
      s.value = String(initial);
      label.appendChild(s);
      controls.appendChild(label);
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
    var items = [];
    ctrls.forEach(function (c, ci) {
      ends.forEach(function (e) {
        items.push({ label: c + ": " + e, colour: END_COLOURS[e] || GREY, symbol: ci === 0 ? "circle-open" : "x", c: c, e: e });
      });
    });
    function draw() {
      var xs = cols[spec.params[Number(px.value)][1]];
      var ys = cols[spec.outcomes[Number(py.value)][1]];
      var traces = items.map(function (it) {
        var x = [], y = [];
        spec.controller.forEach(function (c, i) {
          if (c === it.c && spec.end[i] === it.e) { x.push(xs[i]); y.push(ys[i]); }
        });
        return { type: "scatter", mode: "markers", hoverinfo: "x+y", x: x, y: y, marker: { color: it.colour, symbol: it.symbol, size: 8 } };
      });
      return Plotly.react(plot, traces, { showlegend: false, height: 420, margin: { l: 70, r: 10, t: 10, b: 50 } }, PLOTLY_CONFIG);
    }
    px.addEventListener("change", draw);
    py.addEventListener("change", draw);
    pending.push(draw());
    legend(host, items.map(function (it) { return { label: it.label + (it.symbol === "x" ? " (×)" : " (○)"), colour: it.colour }; }));
  }

  var errors = [];
  var pending = [];
  var timings = [];
  var started = performance.now();
  // uPlot charts first (fast), then the plotly ones (the WebGL 3-D view is
  // the slowest), after the browser has had a chance to paint.
  function isPlotly(spec) { return spec.kind === "path3d" || spec.kind === "plane" || spec.kind === "scatter"; }
  function drawCharts(which) {
    data.charts.forEach(function (spec, i) {
      var host = document.getElementById("chart-" + i);
      if (!host || !which(spec)) { return; }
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
  }
  drawCharts(function (spec) { return !isPlotly(spec); });
  var plotly = new Promise(function (resolve, reject) {
    setTimeout(function () {
      drawCharts(isPlotly);
      Promise.all(pending).then(resolve, reject);
    }, 0);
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
  // Drawn: every chart, including plotly's asynchronous part.
  plotly.then(function () {
    document.body.setAttribute("data-drawn-ms", String(Math.round(performance.now())));
    document.body.setAttribute("data-drawn", errors.length ? "with-errors" : "yes");
  }, function (e) {
    document.body.setAttribute("data-drawn", "with-errors");
    throw e;
  }).then(function () {
    if (errors.length) { throw errors[0]; }
  });
  if (errors.length) { throw errors[0]; }
})();
