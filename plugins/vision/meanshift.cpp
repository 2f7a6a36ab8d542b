#include "meanshift.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "acm_clothes.hpp"
#include "colour.hpp"

namespace skygraph::vision {

void MeanShiftTracker::process(Context& ctx) {
  const Frame& f = ctx.get(kFrame);
  if (const BodyRegion* init = ctx.try_get(kInit)) {
    model_ = *init;
    window_ = init->box.boundingRect2f();
    has_model_ = true;
  }
  if (!has_model_) return;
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
  const cv::Point2f centre(window_.x + window_.width / 2, window_.y + window_.height / 2);
  const cv::Rect search = around(centre, window_.width * s / 2, window_.height * s / 2, size);
  if (search.width < 4 || search.height < 4) return;  // wandered off the image
  cv::Mat hsv;
  cv::cvtColor(f.image(search), hsv, cv::COLOR_BGR2HSV);
  const cv::Mat bp = back_project(hsv, model_.histogram, model_.channel);
  cv::Rect w(cvRound(window_.x) - search.x, cvRound(window_.y) - search.y, cvRound(window_.width), cvRound(window_.height));
  w = clip(w, bp.size());
  if (w.width < 2 || w.height < 2) return;
  cv::meanShift(bp, w, cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, param(kIterations), 0.5));
  window_.x = float(w.x + search.x);
  window_.y = float(w.y + search.y);
  BodyRegion out = model_;
  out.contour.clear();
  const cv::Point2f c(window_.x + window_.width / 2, window_.y + window_.height / 2);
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
      out.box = with_model_size(box, model_.box);
    } else {
      out.box = cv::RotatedRect(c, model_.box.size, model_.box.angle);
    }
  } else {
    out.box = cv::RotatedRect(c, model_.box.size, 0);
  }
  ctx.emit(kRegion, std::move(out));
}

}  // namespace skygraph::vision
