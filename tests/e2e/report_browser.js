// Opens skygraph report pages in a real browser (Debian's Chromium, headless, driven by npm's
// puppeteer-core) from the file, the way a user double-clicks report.html: no server, no network.
// Per page: no console error and no uncaught exception; every plot rendered (its <svg> exists,
// has marks and a non-zero size; none failed); the page's own text has what the caller expects;
// a PNG screenshot; the time from navigation to every plot drawn.
//   node report_browser.js [--chromium PATH] PAGE SHOT.png [--expect TEXT]... [PAGE SHOT.png ...]
// Exit 0 when every page passes; 1 with the reasons otherwise; 77 when no browser is installed.
"use strict";
const fs = require("fs");
const path = require("path");

const args = process.argv.slice(2);
let chromium = process.env.CHROMIUM || "/usr/bin/chromium";
const pages = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === "--chromium") chromium = args[++i];
  else if (args[i] === "--expect") pages[pages.length - 1].expect.push(args[++i]);
  else pages.push({ file: path.resolve(args[i]), shot: path.resolve(args[++i]), expect: [] });
}
if (!pages.length || pages.some((p) => !p.shot)) {
  console.error("usage: node report_browser.js [--chromium PATH] PAGE SHOT.png [--expect TEXT]... ...");
  process.exit(2);
}
if (!fs.existsSync(chromium)) {
  console.error(`no browser at ${chromium} (apt install chromium): skipped`);
  process.exit(77);
}
let puppeteer;
try {
  puppeteer = require(process.env.PUPPETEER_CORE || "/var/cache/skygraph/npm/node_modules/puppeteer-core");
} catch (e) {
  console.error(`puppeteer-core is not installed (.ci/dev installs it): ${e.message}`);
  process.exit(1);
}

(async () => {
  const browser = await puppeteer.launch({
    executablePath: chromium,
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run"],
  });
  let bad = 0;
  try {
    for (const p of pages) {
      const problems = [];
      const page = await browser.newPage();
      await page.setViewport({ width: 1200, height: 900 });
      page.on("console", (m) => { if (m.type() === "error") problems.push(`console error: ${m.text()}`); });
      page.on("pageerror", (e) => problems.push(`uncaught: ${e.message}`));
      page.on("requestfailed", (r) => problems.push(`request failed: ${r.url().slice(0, 120)}`));
      page.on("request", (r) => { if (!r.url().startsWith("file:") && !r.url().startsWith("data:")) problems.push(`network request: ${r.url()}`); });
      const t0 = Date.now();
      await page.goto("file://" + p.file, { waitUntil: "load", timeout: 60000 });
      try {
        await page.waitForFunction(() => document.body && document.body.dataset.rendered !== undefined, { timeout: 60000 });
      } catch (e) {
        problems.push("the plots did not finish within 60 s");
      }
      const ms = Date.now() - t0;
      const r = await page.evaluate(() => {
        const plots = Array.from(document.querySelectorAll("div.plot")).map((d) => {
          const svg = d.querySelector("svg");
          const box = svg ? svg.getBoundingClientRect() : { width: 0, height: 0 };
          const marks = svg ? svg.querySelectorAll("path, rect, line, circle, symbol, text").length : 0;
          return { id: d.id, svg: !!svg, w: box.width, h: box.height, marks, error: d.classList.contains("plot-error") };
        });
        return { plots, declared: document.body.dataset.plots, rendered: document.body.dataset.rendered,
                 failed: document.body.dataset.failed || "0", text: document.body.innerText };
      });
      for (const q of r.plots)
        if (!q.svg || q.w < 20 || q.h < 20 || q.marks < 3 || q.error)
          problems.push(`plot ${q.id}: ${q.svg ? `svg ${q.w}x${q.h} with ${q.marks} marks` : "no svg"}${q.error ? ", failed" : ""}`);
      if (r.failed !== "0") problems.push(`${r.failed} plot(s) failed`);
      if (String(r.plots.length) !== r.declared) problems.push(`${r.plots.length} plot containers for ${r.declared} plots`);
      if (!r.plots.length) problems.push("no plot in the page");
      for (const e of p.expect) if (!r.text.includes(e)) problems.push(`the page does not say "${e}"`);
      // The page as it opened, before the reader touches it.
      fs.mkdirSync(path.dirname(p.shot), { recursive: true });
      await page.screenshot({ path: p.shot, fullPage: true });
      // What a reader does: every sort order of the bars (the plot redrawn each time), a click on
      // every sortable table's headers (rows reordered, none lost).
      const used = await page.evaluate(async () => {
        const out = [];
        for (const s of document.querySelectorAll("div.plot select")) {
          for (const o of s.options) {
            s.value = o.value;
            s.dispatchEvent(new Event("change"));
            await new Promise((res) => setTimeout(res, 150));
            const svg = s.closest("div.plot").querySelector("svg");
            out.push(svg && svg.querySelectorAll("path, rect").length > 3 ? "" : `sorting by "${o.value}" left no bars`);
          }
        }
        for (const t of document.querySelectorAll("table.sortable")) {
          const n = t.tBodies[0].rows.length;
          for (const th of t.querySelectorAll("thead th")) th.click();
          if (t.tBodies[0].rows.length !== n) out.push("sorting a table lost rows");
        }
        return out.filter((x) => x);
      });
      problems.push(...used);
      const kb = (fs.statSync(p.file).size / 1024).toFixed(0);
      console.log(`${p.file}: ${r.plots.length} plots rendered in ${ms} ms (${kb} KB page); screenshot ${p.shot}`);
      for (const q of problems) console.log(`  FAIL ${q}`);
      if (problems.length) bad++;
      await page.close();
    }
  } finally {
    await browser.close();
  }
  process.exit(bad ? 1 : 0);
})().catch((e) => {
  console.error(e);
  process.exit(1);
});
