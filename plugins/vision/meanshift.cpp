#include "meanshift.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "acm_clothes.hpp"
#include "colour.hpp"

namespace skygraph::vision {

namespace {
// A region cut by the image border: Mean Shift settles on the centroid of its visible part,
// inside the picture, off its true centre (half a head at low altitude). Along a cut axis
// the far edge of the mass is still seen: the centre is half the window back from it.
cv::Point2f uncut_centre(const cv::Mat& bp, const cv::Rect& w, cv::Rect search, cv::Size image, cv::Point2f c) {
  const bool top = search.y + w.y <= 1, bottom = search.y + w.br().y >= image.height - 1;
  const bool left = search.x + w.x <= 1, right = search.x + w.br().x >= image.width - 1;
  if (!(top || bottom || left || right)) return c;
  // The mass profile across the window, walked from its middle outwards on the far side
  // until it fades: one body's extent, not the next person's.
  auto far_edge = [&](bool rows, bool towards_high) {
    cv::Mat prof;
    cv::reduce(rows ? bp(cv::Rect(w.x, 0, w.width, bp.rows)) : bp(cv::Rect(0, w.y, bp.cols, w.height)), prof,
               rows ? 1 : 0, cv::REDUCE_SUM, CV_32F);
    if (!rows) prof = prof.t();
    const int from = rows ? w.y + w.height / 2 : w.x + w.width / 2, n = prof.rows;
    double mx = 0;
    cv::minMaxLoc(prof(cv::Range(rows ? w.y : w.x, rows ? w.br().y : w.br().x), cv::Range::all()), nullptr, &mx);
    int k = std::clamp(from, 0, n - 1);
    while (k + (towards_high ? 1 : -1) >= 0 && k + (towards_high ? 1 : -1) < n && prof.at<float>(k) > 0.25 * mx)
      k += towards_high ? 1 : -1;
    return mx > 0 ? k : -1;
  };
  if ((top || bottom) && !(top && bottom)) {
    const int e = far_edge(true, top);
    if (e >= 0) c.y = float(search.y + (top ? e - w.height / 2.0 : e + w.height / 2.0));
  }
  if ((left || right) && !(left && right)) {
    const int e = far_edge(false, left);
    if (e >= 0) c.x = float(search.x + (left ? e - w.width / 2.0 : e + w.width / 2.0));
  }
  return c;
}
}  // namespace

void MeanShiftTracker::resize(double scale) {
  const cv::Point2f c(window_.x + window_.width / 2, window_.y + window_.height / 2);
  const cv::Size2f now(float(model_size_.width * scale), float(model_size_.height * scale));
  const float g = model_.box.size.width > 0 ? now.width / model_.box.size.width : 1.f;
  window_.width *= g, window_.height *= g;
  window_.x = c.x - window_.width / 2, window_.y = c.y - window_.height / 2;
  model_.box.size = now;
}

void MeanShiftTracker::process(Context& ctx) {
  const Frame& f = ctx.get(kFrame);
  if (const BodyRegion* init = ctx.try_get(kInit)) {
    model_ = *init;
    model_size_ = init->box.size;
    window_ = init->box.boundingRect2f();
    restart_size();  // references are taken from this tick on
    has_model_ = true;
  }
  if (!has_model_) return;
  resize(follow_size(ctx.try_get(kScale), ctx.try_get(kState), param(kRescale)));
  if (const Target* t = ctx.try_get(kRecenter); t && t->missing <= param(kRecenterMax)) {
    const cv::Point2f c = param(kPart) == "head" ? t->head.center : t->body.center;
    window_.x = c.x - window_.width / 2;
    window_.y = c.y - window_.height / 2;
  }
  const cv::Size size = f.image.size();
  // Keep the window on the image: a tracker that wandered off must still report,
  // so existence can say "lost" and redetection can run.
  window_.width = std::min(window_.width, float(size.width - 2));
  window_.height = std::min(window_.height, float(size.height - 2));
  window_.x = std::clamp(window_.x, 0.f, float(size.width) - window_.width - 1);
  window_.y = std::clamp(window_.y, 0.f, float(size.height) - window_.height - 1);
  const float s = float(param(kSearch));
  const cv::Point2f centre(window_.x + window_.width / 2, window_.y + window_.height / 2);  // where this frame starts
  const cv::Rect search = around(centre, window_.width * s / 2, window_.height * s / 2, size);
  if (search.width < 4 || search.height < 4) return;  // wandered off the image
  cv::Mat hsv;
  cv::cvtColor(f.image(search), hsv, cv::COLOR_BGR2HSV);
  // The head keeps its one-channel histogram: on the tuning set shifting a head on joint
  // colours tracked worse (mean of six cells 61.6 -> 58.3 %); a bald head's hands share them.
  cv::Mat bp = back_project(hsv, model_.histogram, model_.channel);
  if (param(kJoint) && param(kPart) == "body" && joint_model(model_.colours)) {
    // The histogram's weight times the joint likelihood over "no opinion" (128): the
    // surroundings' colours drop out, a colour not seen at acquisition (the shirt in sun
    // after shade) keeps the histogram's weight.
    cv::multiply(bp, joint_back_project(hsv, model_.colours), bp, 1.0 / 128);
  }
  cv::Rect w(cvRound(window_.x) - search.x, cvRound(window_.y) - search.y, cvRound(window_.width), cvRound(window_.height));
  w = clip(w, bp.size());
  if (w.width < 2 || w.height < 2) return;
  cv::meanShift(bp, w, cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, param(kIterations), 0.5));
  window_.x = float(w.x + search.x);
  window_.y = float(w.y + search.y);
  BodyRegion out = model_;
  out.contour.clear();
  const cv::Point2f c = uncut_centre(bp, w, search, size, {window_.x + window_.width / 2, window_.y + window_.height / 2});
  if (model_.channel == 0) {
    // The clothes: the torso's rotated rectangle within the window.
    // Only the window can hold the torso: fit it there (plus a margin), not over the search area.
    const cv::Rect fitwin = clip(cv::Rect(w.x - 4, w.y - 4, w.width + 8, w.height + 8), bp.size());
    cv::Mat mask = cv::Mat::zeros(fitwin.size(), CV_8U);
    cv::threshold(bp(w), mask(w - fitwin.tl()), 60, 255, cv::THRESH_BINARY);
    const double torso = std::min(model_.box.size.width, model_.box.size.height);
    cv::RotatedRect box = torso_box(mask, torso);
    box.center += cv::Point2f(float(fitwin.x), float(fitwin.y));
    if (box.size.area() > 0.2 * model_.box.size.area()) {
      box.center += cv::Point2f(float(search.x), float(search.y));
      out.box = with_model_size(box, model_.box, model_.pixel_aspect);
    } else {
      out.box = cv::RotatedRect(c, model_.box.size, model_.box.angle);
    }
  } else {
    out.box = cv::RotatedRect(c, model_.box.size, 0);
  }
  if (param(kPart) == "head") {  // the detector measured the head this frame
    const float r = std::max(model_.box.size.width, model_.box.size.height) / 2;
    if (const Circle* k = head_detection_near(ctx.try_get(kDetections), out.box.center, r, param(kSnap), centre, param(kSnapScore))) {
      out.box.center = k->center;
      // The detector measured the head's size too: the model's size follows it, slowly.
      const double want = double(k->radius) / (0.5 * std::max(model_size_.width, model_size_.height));
      window_.x = k->center.x - window_.width / 2, window_.y = k->center.y - window_.height / 2;
      resize(follow_size(want, 0.5 * param(kRescale)));
      out.box.size = model_.box.size;
    }
  }
  ctx.emit(kRegion, std::move(out));
}

}  // namespace skygraph::vision
