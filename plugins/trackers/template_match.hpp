#pragma once

#include <skygraph/contracts/tracker.hpp>

namespace skygraph::trackers {

// The study's eq. 7 and 8 over every placement of `templ` in `image` (both CV_8U,
// one channel): result(y, x) = sum (I(x+i, y+j) - T(i, j))^2, resp. sum |I - T|.
cv::Mat ssd_map(const cv::Mat& image, const cv::Mat& templ);
cv::Mat sad_map(const cv::Mat& image, const cv::Mat& templ);

// Template matching in a search window around the last position (the study's
// first candidate, eq. 7/8), with normalised cross-correlation as a third measure.
// Grey level at 1/scale resolution; the template can be kept, replaced every
// frame, or blended in.
class TemplateMatch : public BoxTracker {
 public:
  static constexpr Param<std::string> kMethod{"method", "ssd", "match measure", one_of("ssd|sad|ncc")};
  static constexpr Param<double> kSearch{"search", 2.0, "search window, in region sizes", range(1.05, 10)};
  static constexpr Param<int> kScale{"scale", 2, "match at 1/scale resolution", range(1, 8)};
  static constexpr Param<std::string> kUpdate{"update", "blend", "template update: never, every frame, or blend",
                                              one_of("never|always|blend")};
  static constexpr Param<double> kAlpha{"alpha", 0.1, "blend: weight of the new patch", range(0, 1)};
  static NodeSpec spec() {
    return tracker_spec("trackers.template_match", "SSD / SAD / NCC template matching in a search window", kMethod,
                        kSearch, kScale, kUpdate, kAlpha);
  }

 protected:
  void start(const cv::Mat& bgr, const cv::Rect& box) override;
  bool step(const cv::Mat& bgr, cv::Rect& box) override;

 private:
  cv::Mat grey(const cv::Mat& bgr, const cv::Rect& r) const;
  cv::Mat templ_;  // CV_32F while blending, at 1/scale
};

}  // namespace skygraph::trackers
