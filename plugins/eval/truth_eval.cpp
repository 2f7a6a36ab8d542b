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
  OutputFile probe(run.output_file(param(kFile)));
}

void TruthEval::process(Context& ctx) {
  const GroundTruth& gt = ctx.get(kTruth);
  const PersonTruth* truth = nullptr;
  for (const auto& p : gt.people)
    if (p.is_target) truth = &p;
  const bool airborne = gt.drone_z_m > 0.2;
  if (!truth || !truth->visible) {
    ticks_.push_back({false, false, airborne});
    return;
  }
  ++c_.frames;
  const Target* t = ctx.try_get(kTarget);
  if (truth->moving) ++c_.moving;
  if (!t || !t->present) {
    ticks_.push_back({true, false, airborne});
    return;
  }
  ++c_.reported;
  const bool head = cv::norm(t->head.center - truth->head.center) <= truth->head.radius;
  c_.head += head;
  const bool tracked = head && iou(t->body.boundingRect2f(), truth->body.boundingRect2f()) >= param(kIou);
  c_.tracking += tracked;
  ticks_.push_back({true, tracked, airborne});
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
    OutputFile j(run_.output_file(param(kFile)));
    j << "{\n  \"label\": \"" << label << "\",\n  \"frames\": " << c_.frames << ",\n  \"moving_frames\": " << c_.moving
      << ",\n  \"reported\": " << c_.reported << ",\n  \"head_sr\": " << sr(c_.head, c_.frames)
      << ",\n  \"tracking_sr\": " << sr(c_.tracking, c_.frames) << ",\n  \"direction_sr\": " << sr(c_.direction, c_.moving);
    // The episode verdict, over the last frames of the run.
    const size_t tail = std::min(ticks_.size(), size_t(param(kEpisodeTail)));
    size_t tracked = 0;
    for (size_t i = ticks_.size() - tail; i < ticks_.size(); ++i) tracked += ticks_[i].tracked;
    std::int64_t out_of_view = 0, longest = 0;
    for (const auto& k : ticks_) out_of_view = k.visible ? 0 : out_of_view + 1, longest = std::max(longest, out_of_view);
    const bool up = !ticks_.empty() && ticks_.back().airborne;
    const bool ok = up && tail > 0 && ticks_.back().visible && 2 * tracked >= tail;
    j << ",\n  \"episode_success\": " << (ok ? "true" : "false") << ",\n  \"episode_end\": \""
      << (ticks_.empty() ? "no frames" : !up ? "landed" : !ticks_.back().visible ? "target out of view" : ok ? "following" : "not tracked")
      << "\",\n  \"longest_out_of_view_frames\": " << longest << "\n}\n";
    j.close();
  }
  char row[256];
  std::snprintf(row, sizeof row, "| %s | %lld | %.1f %% | %.1f %% | %.1f %% |", label.c_str(),
                static_cast<long long>(c_.frames), 100 * sr(c_.head, c_.frames), 100 * sr(c_.tracking, c_.frames),
                100 * sr(c_.direction, c_.moving));
  OutputFile m(run_.output_file(param(kTable)));
  m << "| sequence | frames | head detection | tracking | direction within " << param(kTolerance) << " deg |\n"
    << "|---|---|---|---|---|\n" << row << "\n";
  m.close();
  std::cerr << "eval: " << row << "\n";
}

}  // namespace skygraph::eval

SKYGRAPH_PLUGIN(skygraph::eval::TruthEval)
