#include "truth_eval.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>

namespace skygraph::eval {

double iou(const cv::Rect2f& a, const cv::Rect2f& b) {
  const float inter = (a & b).area();
  const float uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0;
}

namespace {
bool on_head(cv::Point2f p, const PersonTruth& t) { return cv::norm(p - t.head.center) <= t.head.radius; }
bool in_body(cv::Point2f p, const PersonTruth& t) { return t.body.boundingRect2f().contains(p); }
// The design's tracking success: head success and body IoU, on the right person.
bool tracks(const Target& t, const PersonTruth& truth, double min_iou) {
  return on_head(t.head.center, truth) && iou(t.body.boundingRect2f(), truth.body.boundingRect2f()) >= min_iou;
}
}  // namespace

double body_scale(const cv::RotatedRect& box, const cv::RotatedRect& truth) {
  const double a = double(box.size.area()), b = double(truth.size.area());
  return a > 0 && b > 0 ? std::sqrt(a / b) : NAN;
}

bool size_alone(const cv::RotatedRect& box, const cv::RotatedRect& truth, double min_iou) {
  // The true box moved to ours and turned to our long side: its size is all that differs.
  const float long_side = box.angle + (box.size.width >= box.size.height ? 0.f : 90.f);
  const cv::Size2f sized(std::max(truth.size.width, truth.size.height), std::min(truth.size.width, truth.size.height));
  return iou(cv::RotatedRect(box.center, sized, long_side).boundingRect2f(), truth.boundingRect2f()) >= min_iou;
}

void TruthEval::open(const RunInfo& run) {
  run_ = run;
  open_ = true;
  // Fail before the run, not after it, if the output cannot be written.
  OutputFile probe(run.output_file(param(kFile)));
  if (!param(kDiagnosis).empty()) {
    diag_.open(run.output_file(param(kDiagnosis)));
    diag_ << "frame";
    for (const auto& st : diagnosis_stages()) diag_ << "," << st;
    diag_ << ",lost_at,body_scale,size_alone\n";
  }
}

void TruthEval::diagnose(Context& ctx, const GroundTruth& gt, const PersonTruth& truth, const Target* final) {
  if (!diag_.is_open()) return;
  // -1: stage not connected (or silent this frame); 0 lost; 1 has it.
  auto right = [&](const Target* t) { return t ? int(t->present && on_head(t->head.center, truth)) : -1; };
  int v[9];
  const Circles* heads = ctx.try_get(kHeads);
  v[0] = heads ? int(std::any_of(heads->items.begin(), heads->items.end(), [&](const Circle& c) { return on_head(c.center, truth); })) : -1;
  v[1] = model_right_ < 0 ? 0 : model_right_;
  const BodyRegion* ht = ctx.try_get(kHeadTrack);
  const BodyRegion* bt = ctx.try_get(kBodyTrack);
  v[2] = ht ? int(on_head(ht->box.center, truth)) : -1;
  v[3] = bt ? int(in_body(bt->box.center, truth)) : -1;
  const Target* ex = ctx.try_get(kExist);
  v[4] = ex ? int(ex->present) : -1;
  v[5] = right(ctx.try_get(kPerson));
  v[6] = right(ctx.try_get(kRedetect));
  v[7] = final && right(final) == 1;
  // The right person with a box that does not overlap theirs: a size or angle to work on, not
  // a labelling failure (tune: most frames lost "at labelling" with the head right were this).
  v[8] = v[7] && iou(final->body.boundingRect2f(), truth.body.boundingRect2f()) >= param(kIou);
  std::string lost;
  if (!(v[7] && v[8])) {
    const int from = model_right_ == 1 ? 2 : 0, to = model_right_ == 1 ? 9 : 2;
    for (int k = from; k < to && lost.empty(); ++k)
      if (v[k] == 0) lost = diagnosis_stages()[size_t(k)];
    if (lost.empty()) lost = "clothes";
  }
  diag_ << gt.frame;
  for (int x : v) diag_ << "," << (x < 0 ? "" : std::to_string(x));
  diag_ << "," << lost << ",";
  // On the right person: how large the box is against theirs, and whether a box lost only
  // for its size (a child under an adult's box) would have passed with their size.
  if (v[7] == 1) {
    // A box of no size (a chain that reports the head only) has no scale: empty, not "nan",
    // which every reader of the file would refuse.
    const double scale = body_scale(final->body, truth.body);
    char text[16] = "";
    if (std::isfinite(scale)) std::snprintf(text, sizeof text, "%.3f", scale);
    diag_ << text << "," << int(lost == "body_box" && size_alone(final->body, truth.body, param(kIou)));
  } else {
    diag_ << ",";
  }
  diag_ << "\n";
  diag_.check();
}

void TruthEval::process(Context& ctx) {
  const GroundTruth& gt = ctx.get(kTruth);
  const PersonTruth* truth = nullptr;
  for (const auto& p : gt.people)
    if (p.is_target) truth = &p;
  if (const BodyRegion* c = ctx.try_get(kClothes)) {
    // The model is the target's when it was taken on the target, not on someone in its clothes.
    const PersonTruth* nearest = nullptr;
    for (const auto& p : gt.people)
      if (p.visible && (!nearest || cv::norm(p.body.center - c->box.center) < cv::norm(nearest->body.center - c->box.center)))
        nearest = &p;
    model_right_ = nearest && nearest->is_target && in_body(c->box.center, *nearest);
  }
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
    diagnose(ctx, gt, *truth, t);
    return;
  }
  ++c_.reported;
  const bool head = on_head(t->head.center, *truth);
  c_.head += head;
  const bool tracked = tracks(*t, *truth, param(kIou));
  c_.tracking += tracked;
  diagnose(ctx, gt, *truth, t);
  ticks_.push_back({true, tracked, airborne});
  if (truth->moving && head) {  // someone else's direction is no success
    c_.direction += angle_between(t->direction_deg, truth->direction_deg) < param(kTolerance);
  }
}

void TruthEval::close() {
  if (!open_) return;
  open_ = false;
  if (diag_.is_open()) diag_.close();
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
