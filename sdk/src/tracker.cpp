// The tracker contract's shared behaviour (skygraph/contracts/tracker.hpp).
#include "skygraph/contracts/tracker.hpp"

#include <algorithm>
#include <cmath>

namespace skygraph {

const Circle* head_detection_near(const Circles* det, cv::Point2f centre, float radius, double snap, cv::Point2f start,
                                  double min_score) {
  if (!det || snap <= 0) return nullptr;
  const Circle* best = nullptr;
  for (const auto& k : det->items)
    if (k.score >= min_score && cv::norm(k.center - centre) < snap * radius && cv::norm(k.center - start) < radius &&
        (!best || cv::norm(k.center - centre) < cv::norm(best->center - centre)))
      best = &k;
  return best;
}

double SizeFollow::follow_size(const BodyRegion* ref, const DroneState* st, double rate) {
  if (rate <= 0) return size_scale;
  double want = size_scale;
  const double r = ref ? double(std::max(ref->box.size.width, ref->box.size.height)) : 0;
  if (r > 0 && std::isfinite(r)) {
    if (ref_size <= 0) ref_size = r;
    want = r / ref_size;
  } else if (st && std::isfinite(st->altitude_m) && st->altitude_m > 0.3) {
    if (ref_alt <= 0) ref_alt = st->altitude_m;
    want = ref_alt / st->altitude_m;
  }
  return follow_size(want, rate);
}

double SizeFollow::follow_size(double want, double rate) {
  if (rate > 0 && std::isfinite(want) && want > 0) size_scale += rate * (std::clamp(want, 0.2, 5.0) - size_scale);
  return size_scale;
}

namespace {
cv::Rect centred(cv::Point2f c, cv::Size s, cv::Size img) {
  const int w = std::min(s.width, img.width - 2), h = std::min(s.height, img.height - 2);
  const int x = std::clamp(cvRound(c.x - w / 2.f), 0, img.width - w - 1);
  const int y = std::clamp(cvRound(c.y - h / 2.f), 0, img.height - h - 1);
  return {x, y, std::max(w, 1), std::max(h, 1)};
}
cv::Point2f centre(const cv::Rect& r) { return {r.x + r.width / 2.f, r.y + r.height / 2.f}; }
}  // namespace

cv::RotatedRect BoxTracker::report(const cv::Rect& box) const {
  return cv::RotatedRect(centre(box), model_.box.size, model_.box.angle);
}

void BoxTracker::process(Context& ctx) {
  const Frame& f = ctx.get(kFrame);
  const cv::Size size = f.image.size();
  if (size.width < 4 || size.height < 4) return;
  if (const BodyRegion* init = ctx.try_get(kInit)) {
    model_ = *init;
    model_size_ = init->box.size;
    box_ = centred(init->box.center, init->box.boundingRect().size(), size);
    start(f.image, box_);
    restart_size();
    started_scale_ = 1;
    started_ = true;
  }
  if (!started_) return;
  bool moved = false;
  // The size follows its measurement; a method that keeps its box size restarts on the new size
  // once it is a fifth off (restarts are costly).
  const double scale = follow_size(ctx.try_get(kScale), ctx.try_get(kState), param(kRescale));
  model_.box.size = cv::Size2f(float(model_size_.width * scale), float(model_size_.height * scale));
  if (std::abs(scale / started_scale_ - 1) > 0.2) {
    const double g = scale / started_scale_;
    box_ = centred(centre(box_), cv::Size(std::max(4, int(box_.width * g)), std::max(4, int(box_.height * g))), size);
    start(f.image, box_);
    started_scale_ = scale;
    moved = true;
  }
  if (const Target* t = ctx.try_get(kRecenter); t && t->missing <= param(kRecenterMax)) {
    // The chain's final answer (a redetection, a corrected body) outranks this tracker:
    // meanshift just moves its window; a learning tracker has to restart there.
    const cv::Point2f c = param(kPart) == "head" ? t->head.center : t->body.center;
    if (cv::norm(c - centre(box_)) > param(kRestart) * std::max(box_.width, box_.height)) {
      box_ = centred(c, box_.size(), size);
      start(f.image, box_);
      moved = true;
    }
  }
  const cv::Point2f from = centre(box_);  // where this frame starts
  cv::Rect next = box_;
  if (!moved && step(f.image, next)) box_ = centred(centre(next), next.size(), size);
  if (param(kPart) == "head") {  // the detector measured the head this frame: restart on it when apart
    const float r = float(std::max(box_.width, box_.height)) / 2;
    const Circle* k = head_detection_near(ctx.try_get(kDetections), centre(box_), r, param(kSnap), from, param(kSnapScore));
    if (k) {
      // A learning tracker restarts only for a real correction (as for re-centring): its
      // start is costly (CSRT ~20 ms) and a pixel or two is what it would follow anyway.
      const bool far = cv::norm(k->center - centre(box_)) > param(kRestart) * std::max(box_.width, box_.height);
      box_ = centred(k->center, box_.size(), size);
      if (far) start(f.image, box_);
    }
  }
  // Report even when lost: vision.existence decides, and redetection needs the chance.
  BodyRegion out = model_;
  out.contour.clear();
  out.box = report(box_);
  ctx.emit(kRegion, std::move(out));
}

}  // namespace skygraph
