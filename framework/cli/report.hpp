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
#include <map>
#include <string>
#include <vector>

namespace skygraph::cli {

// Writes the page (default DIR/report.html) and returns its path. Throws Error naming the file
// when DIR is neither kind of folder or an input cannot be read.
std::filesystem::path write_report(const std::filesystem::path& dir, const std::filesystem::path& out = {});
// The command: exit 0, or 2 with the reason.
int report(const std::string& dir, const std::string& out);
// Whether this binary has the plotting library inlined (else the page has tables only, and says so).
bool report_has_plots();

// What a run folder's diagnosis.csv says (compare's table and the page read it the same way): its
// frames, the stage columns in chain order, and per stage the frames first lost there; under
// kSizeAlone, the body_box frames its size alone lost (size_alone 1). No file: nothing, 0 frames.
inline constexpr const char* kSizeAlone = "body_box size alone";
// `body_scale`, when given: the median of body_scale over the frames that have one (NAN: none).
std::map<std::string, double> read_diagnosis(const std::filesystem::path& file, double& frames,
                                             std::vector<std::string>& stages, double* body_scale = nullptr);
double median(std::vector<double> v);  // 0 when empty

}  // namespace skygraph::cli
