#include "truth_eval.hpp"

#include <cmath>
#include <fstream>
#include <iostream>

namespace skygraph::eval {

double iou(const cv::Rect2f& a, const cv::Rect2f& b) {
  const float inter = (a & b).area();
  const float uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0;
}

void TruthEval::open(const RunInfo& run) {
  run_ = run;
  open_ = true;
  // Fail before the run, not after it, if the output cannot be written.
  std::ofstream probe(run.output_file(param(kFile)));
  if (!probe) throw Error("cannot write " + run.output_file(param(kFile)).string());
}

void TruthEval::process(Context& ctx) {
  const GroundTruth& gt = ctx.get(kTruth);
  const PersonTruth* truth = nullptr;
  for (const auto& p : gt.people)
    if (p.is_target) truth = &p;
  if (!truth || !truth->visible) return;
  ++c_.frames;
  const Target* t = ctx.try_get(kTarget);
  if (truth->moving) ++c_.moving;
  if (!t || !t->present) return;
  ++c_.reported;
  const bool head = cv::norm(t->head.center - truth->head.center) <= truth->head.radius;
  c_.head += head;
  c_.tracking += head && iou(t->body.boundingRect2f(), truth->body.boundingRect2f()) >= param(kIou);
  if (truth->moving && head) {  // someone else's direction is no success
    double d = std::fmod(std::abs(t->direction_deg - truth->direction_deg), 360.0);
    d = std::min(d, 360.0 - d);
    c_.direction += d < param(kTolerance);
  }
}

void TruthEval::close() {
  if (!open_) return;
  open_ = false;
  auto sr = [](std::int64_t a, std::int64_t b) { return b > 0 ? double(a) / double(b) : 0.0; };
  const std::string label = param(kLabel).empty() ? run_.node_name : param(kLabel);
  {
    std::ofstream j(run_.output_file(param(kFile)));
    j << "{\n  \"label\": \"" << label << "\",\n  \"frames\": " << c_.frames << ",\n  \"moving_frames\": " << c_.moving
      << ",\n  \"reported\": " << c_.reported << ",\n  \"head_sr\": " << sr(c_.head, c_.frames)
      << ",\n  \"tracking_sr\": " << sr(c_.tracking, c_.frames) << ",\n  \"direction_sr\": " << sr(c_.direction, c_.moving)
      << "\n}\n";
  }
  char row[256];
  std::snprintf(row, sizeof row, "| %s | %lld | %.1f %% | %.1f %% | %.1f %% |", label.c_str(),
                static_cast<long long>(c_.frames), 100 * sr(c_.head, c_.frames), 100 * sr(c_.tracking, c_.frames),
                100 * sr(c_.direction, c_.moving));
  std::ofstream m(run_.output_file(param(kTable)));
  m << "| sequence | frames | head detection | tracking | direction within " << param(kTolerance) << " deg |\n"
    << "|---|---|---|---|---|\n" << row << "\n";
  std::cerr << "eval: " << row << "\n";
}

}  // namespace skygraph::eval

SKYGRAPH_PLUGIN(skygraph::eval::TruthEval)
