// skygraph report: one self-contained HTML page of a run folder (`skygraph run --out DIR`) or a
// comparison folder (`skygraph compare --out DIR`), opened offline in any browser. The tables are
// plain HTML (readable without JavaScript); the plots are Vega-Lite specs rendered by vega-embed,
// both inlined from npm at build time. Large inputs are downsampled (min/max per bucket: a spike
// stays visible), never cut.
//
//   skygraph report out/compare                 # out/compare/report.html
//   skygraph report out/sim_tracking -o r.html
#pragma once

#include <filesystem>
#include <string>

namespace skygraph::cli {

// Writes the page (default DIR/report.html) and returns its path. Throws Error naming the file
// when DIR is neither kind of folder or an input cannot be read.
std::filesystem::path write_report(const std::filesystem::path& dir, const std::filesystem::path& out = {});
// The command: exit 0, or 2 with the reason.
int report(const std::string& dir, const std::string& out);
// Whether this binary has the plotting library inlined (else the page has tables only, and says so).
bool report_has_plots();

}  // namespace skygraph::cli
