#include "template_match.hpp"

#include <opencv2/imgproc.hpp>

namespace skygraph::trackers {

cv::Mat ssd_map(const cv::Mat& image, const cv::Mat& templ) {
  cv::Mat out;
  cv::matchTemplate(image, templ, out, cv::TM_SQDIFF);  // exactly eq. 7
  return out;
}

cv::Mat sad_map(const cv::Mat& image, const cv::Mat& templ) {
  // OpenCV has no SAD mode: one L1 norm per placement (eq. 8).
  const int rows = image.rows - templ.rows + 1, cols = image.cols - templ.cols + 1;
  cv::Mat out(std::max(rows, 0), std::max(cols, 0), CV_32F);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      out.at<float>(y, x) = float(cv::norm(image(cv::Rect(x, y, templ.cols, templ.rows)), templ, cv::NORM_L1));
  return out;
}

cv::Mat TemplateMatch::grey(const cv::Mat& bgr, const cv::Rect& r) const {
  cv::Mat g, small;
  cv::cvtColor(bgr(r), g, cv::COLOR_BGR2GRAY);
  const double s = 1.0 / param(kScale);
  cv::resize(g, small, cv::Size(), s, s, cv::INTER_AREA);
  return small;
}

void TemplateMatch::start(const cv::Mat& bgr, const cv::Rect& box) { grey(bgr, box).convertTo(templ_, CV_32F); }

bool TemplateMatch::step(const cv::Mat& bgr, cv::Rect& box) {
  const cv::Rect img(0, 0, bgr.cols, bgr.rows);
  const double k = param(kSearch);
  const cv::Point2f c(box.x + box.width / 2.f, box.y + box.height / 2.f);
  const cv::Rect search = cv::Rect(cvRound(c.x - box.width * k / 2), cvRound(c.y - box.height * k / 2),
                                   cvRound(box.width * k), cvRound(box.height * k)) & img;
  const cv::Mat area = grey(bgr, search);
  cv::Mat t8;
  templ_.convertTo(t8, CV_8U);
  if (area.cols < t8.cols || area.rows < t8.rows || t8.empty()) return false;
  const std::string m = param(kMethod);
  cv::Mat score;
  if (m == "ssd") score = ssd_map(area, t8);
  else if (m == "sad") score = sad_map(area, t8);
  else cv::matchTemplate(area, t8, score, cv::TM_CCORR_NORMED);
  double lo, hi;
  cv::Point at_lo, at_hi;
  cv::minMaxLoc(score, &lo, &hi, &at_lo, &at_hi);
  const cv::Point best = m == "ncc" ? at_hi : at_lo;
  const int s = param(kScale);
  box.x = search.x + best.x * s;
  box.y = search.y + best.y * s;
  const std::string u = param(kUpdate);
  if (u != "never") {
    const cv::Rect r = cv::Rect(box.x, box.y, t8.cols * s, t8.rows * s) & img;
    cv::Mat patch;
    cv::resize(grey(bgr, r), patch, t8.size(), 0, 0, cv::INTER_AREA);
    patch.convertTo(patch, CV_32F);
    if (u == "always") templ_ = patch;
    else cv::addWeighted(templ_, 1 - param(kAlpha), patch, param(kAlpha), 0, templ_);
  }
  return true;
}

}  // namespace skygraph::trackers
