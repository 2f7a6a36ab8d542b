#pragma once

#include <skygraph/contracts/tracker.hpp>

namespace skygraph::trackers {

// CamShift: Mean Shift on the same colour back-projection as vision.meanshift, with
// the window's size and orientation adapted each frame (Bradski 1998).
class CamShiftTracker : public BoxTracker {
 public:
  static constexpr Param<int> kIterations{"iterations", 10, "mean shift iterations per frame", range(1, 100)};
  static constexpr Param<double> kSearch{"search", 3.0, "colour work window, in region sizes", range(1.2, 10)};
  static NodeSpec spec() {
    return tracker_spec("trackers.camshift", "Continuously adaptive Mean Shift on a colour back-projection",
                        kIterations, kSearch);
  }

 protected:
  void start(const cv::Mat&, const cv::Rect&) override {}
  bool step(const cv::Mat& bgr, cv::Rect& box) override;
  cv::RotatedRect report(const cv::Rect& box) const override;

 private:
  cv::RotatedRect last_;
};

}  // namespace skygraph::trackers
