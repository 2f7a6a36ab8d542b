// A third-party tracker: median flow of corner features (Kalal et al. 2010) with OpenCV's
// pyramidal Lucas-Kanade. It follows texture, not colour, so it holds where a shirt's hue is
// the floor's. Everything the chain needs besides start and step comes with sg::BoxTracker.
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <skygraph/contracts/tracker.hpp>

#include <algorithm>

namespace sg = skygraph;

class MedianFlow : public sg::BoxTracker {
 public:
  static constexpr sg::Param<int> kPoints{"points", 80, "corners tracked in the box", sg::range(8, 500)};
  static constexpr sg::Param<double> kFbError{"fb_error", 1.5, "forward-backward error a point may have (px)", sg::range(0.1, 20)};
  static constexpr sg::Param<int> kMinPoints{"min_points", 6, "fewer surviving points: lost", sg::range(3, 100)};
  static sg::NodeSpec spec() {
    return tracker_spec("example.median_flow", "Median flow of corner features (pyramidal Lucas-Kanade)", kPoints, kFbError,
                        kMinPoints);
  }

 protected:
  // (Re)started: the features are found afresh in the box at the next step.
  void start(const cv::Mat& bgr, const cv::Rect&) override { cv::cvtColor(bgr, prev_, cv::COLOR_BGR2GRAY); }

  bool step(const cv::Mat& bgr, cv::Rect& box) override {
    cv::Mat grey;
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    // Fresh corners each frame in the box: points that left the person are not carried on.
    std::vector<cv::Point2f> from, to, back;
    cv::Mat mask = cv::Mat::zeros(prev_.size(), CV_8U);
    mask(box & cv::Rect({}, prev_.size())).setTo(255);
    cv::goodFeaturesToTrack(prev_, from, param(kPoints), 0.01, 3, mask);
    bool found = false;
    if (int(from.size()) >= param(kMinPoints)) {
      std::vector<uchar> ok, ok_back;
      std::vector<float> err;
      cv::calcOpticalFlowPyrLK(prev_, grey, from, to, ok, err);
      cv::calcOpticalFlowPyrLK(grey, prev_, to, back, ok_back, err);
      std::vector<float> dx, dy;
      for (size_t i = 0; i < from.size(); ++i)
        if (ok[i] && ok_back[i] && cv::norm(back[i] - from[i]) <= param(kFbError))
          dx.push_back(to[i].x - from[i].x), dy.push_back(to[i].y - from[i].y);
      if (int(dx.size()) >= param(kMinPoints)) {  // the median ignores the few points on the background
        std::nth_element(dx.begin(), dx.begin() + dx.size() / 2, dx.end());
        std::nth_element(dy.begin(), dy.begin() + dy.size() / 2, dy.end());
        box.x += cvRound(dx[dx.size() / 2]), box.y += cvRound(dy[dy.size() / 2]);
        found = true;
      }
    }
    prev_ = grey;
    return found;
  }

 private:
  cv::Mat prev_;
};

SKYGRAPH_PLUGIN(MedianFlow)
