#include "camshift.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "colour.hpp"

namespace skygraph::trackers {

bool CamShiftTracker::step(const cv::Mat& bgr, cv::Rect& box) {
  const cv::Point2f c(box.x + box.width / 2.f, box.y + box.height / 2.f);
  const float k = float(param(kSearch));
  const cv::Rect search = vision::around(c, box.width * k / 2, box.height * k / 2, bgr.size());
  if (search.width < 4 || search.height < 4 || model_.histogram.empty()) return false;
  cv::Mat hsv;
  cv::cvtColor(bgr(search), hsv, cv::COLOR_BGR2HSV);
  const cv::Mat bp = vision::back_project(hsv, model_.histogram, model_.channel);
  cv::Rect w = vision::clip(box - search.tl(), bp.size());
  if (w.width < 2 || w.height < 2) return false;
  const cv::RotatedRect r = cv::CamShift(bp, w, cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT,
                                                                  param(kIterations), 0.5));
  if (w.area() == 0 || r.size.area() <= 0) return false;  // the colour vanished
  last_ = cv::RotatedRect(r.center + cv::Point2f(search.tl()), r.size, r.angle);
  // Keep the tracked window at the model's size: CamShift grows onto same-coloured floor.
  box = cv::Rect(cvRound(last_.center.x - box.width / 2.f), cvRound(last_.center.y - box.height / 2.f), box.width,
                 box.height);
  return true;
}

cv::RotatedRect CamShiftTracker::report(const cv::Rect& box) const {
  const cv::Point2f c(box.x + box.width / 2.f, box.y + box.height / 2.f);
  if (last_.size.area() <= 0 || model_.channel != 0) return cv::RotatedRect(c, model_.box.size, model_.box.angle);
  return vision::with_model_size(cv::RotatedRect(c, last_.size, last_.angle), model_.box, model_.pixel_aspect);  // CamShift's orientation
}

}  // namespace skygraph::trackers
