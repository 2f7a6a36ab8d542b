// skygraph report's page script (inlined into report.html at build time, after vega, vega-lite
// and vega-embed). The plots' Vega-Lite specs come from the page's #report-data; the tables are
// already HTML and only gain click-to-sort here. When every plot has rendered, <body> carries
// data-rendered="N" (and data-failed="K" if any failed): what the browser test waits for.
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("report-data").textContent);
  var body = document.body;
  body.dataset.plots = String(data.plots.length);

  // Tables: a click on a header sorts by that column (numbers by their value, else text).
  Array.prototype.forEach.call(document.querySelectorAll("table.sortable"), function (table) {
    var heads = table.querySelectorAll("thead th");
    Array.prototype.forEach.call(heads, function (th, col) {
      th.addEventListener("click", function () {
        var tbody = table.tBodies[0];
        var rows = Array.prototype.slice.call(tbody.rows);
        var fixed = rows.filter(function (r) { return r.classList.contains("study"); });
        rows = rows.filter(function (r) { return !r.classList.contains("study"); });
        var dir = th.dataset.dir === "asc" ? -1 : 1;
        Array.prototype.forEach.call(heads, function (h) { delete h.dataset.dir; });
        th.dataset.dir = dir === 1 ? "asc" : "desc";
        rows.sort(function (a, b) {
          var x = a.cells[col], y = b.cells[col];
          if (!x || !y) return 0;
          var u = x.dataset.v, v = y.dataset.v;
          if (u !== undefined && v !== undefined) return dir * (parseFloat(u) - parseFloat(v));
          if (u !== undefined) return -1;
          if (v !== undefined) return 1;
          return dir * x.textContent.localeCompare(y.textContent);
        });
        rows.concat(fixed).forEach(function (r) { tbody.appendChild(r); });
      });
    });
  });

  if (!data.has_plots || typeof vegaEmbed === "undefined") {
    body.dataset.rendered = "0";
    if (data.plots.length) body.dataset.failed = String(data.plots.length);
    return;
  }
  var opts = { renderer: "svg", actions: false };
  var sorts = {
    "sequence name": "ascending",
    "tracking SR, worst first": { field: "tracking", op: "min", order: "ascending" },
    "tracking SR, best first": { field: "tracking", op: "max", order: "descending" }
  };
  var rendered = 0, failed = 0;
  var done = data.plots.map(function (p) {
    var el = document.getElementById(p.id);
    var target = el;
    if (p.sortable) {  // the reader picks the order of the bars
      var bar = document.createElement("div");  // a line of its own above the chart
      var label = document.createElement("label");
      label.textContent = "sort by ";
      var select = document.createElement("select");
      Object.keys(sorts).forEach(function (k) {
        var o = document.createElement("option");
        o.textContent = k;
        select.appendChild(o);
      });
      label.appendChild(select);
      bar.appendChild(label);
      el.appendChild(bar);
      target = document.createElement("div");
      el.appendChild(target);
      select.addEventListener("change", function () {
        p.spec.encoding.x.sort = sorts[select.value];
        vegaEmbed(target, p.spec, opts).catch(function (e) { console.error("plot " + p.id + ": " + e); });
      });
    }
    return vegaEmbed(target, p.spec, opts).then(function () { rendered++; }, function (e) {
      failed++;
      el.classList.add("plot-error");
      el.textContent = "plot " + p.id + " could not be drawn: " + e;
      console.error("plot " + p.id + ": " + e);
    });
  });
  Promise.all(done).then(function () {
    body.dataset.rendered = String(rendered);
    if (failed) body.dataset.failed = String(failed);
  });
})();
