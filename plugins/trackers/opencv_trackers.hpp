// OpenCV's own trackers behind the same ports, their parameters exposed, so the
// study's choice of Mean Shift can be weighed against modern correlation filters.
#pragma once

#include <opencv2/video/tracking.hpp>

#include <skygraph/contracts/tracker.hpp>

namespace skygraph::trackers {

class OpenCvTracker : public BoxTracker {
 protected:
  virtual cv::Ptr<cv::Tracker> make() const = 0;
  void start(const cv::Mat& bgr, const cv::Rect& box) override;
  bool step(const cv::Mat& bgr, cv::Rect& box) override;

 private:
  cv::Ptr<cv::Tracker> tracker_;
};

// Kernelized Correlation Filter (Henriques 2015), opencv_contrib tracking.
class KcfTracker : public OpenCvTracker {
 public:
  static constexpr Param<double> kDetectThresh{"detect_thresh", 0.5, "detection confidence threshold", range(0, 1)};
  static constexpr Param<double> kSigma{"sigma", 0.2, "Gaussian kernel bandwidth", range(0.001, 10)};
  static constexpr Param<double> kLambda{"lambda", 0.0001, "regularisation", range(0, 1)};
  static constexpr Param<double> kInterp{"interp_factor", 0.075, "model adaptation rate", range(0, 1)};
  static constexpr Param<double> kOutputSigma{"output_sigma_factor", 1.0 / 16, "spatial bandwidth (x target size)", range(0.001, 1)};
  static constexpr Param<bool> kResize{"resize", true, "downscale large targets for speed"};
  static constexpr Param<int> kMaxPatch{"max_patch_size", 80 * 80, "ROI area above which it resizes", range(16, 1 << 22)};
  static constexpr Param<std::string> kFeatures{"features", "gray+cn", "features: grey, colour names (PCA-compressed), or both", one_of("gray|cn|gray+cn")};
  static NodeSpec spec() {
    return tracker_spec("trackers.kcf", "OpenCV KCF correlation-filter tracker", kDetectThresh, kSigma, kLambda, kInterp,
                        kOutputSigma, kResize, kMaxPatch, kFeatures);
  }

 protected:
  cv::Ptr<cv::Tracker> make() const override;
};

// Discriminative Correlation Filter with Channel and Spatial Reliability (Lukezic 2018).
class CsrtTracker : public OpenCvTracker {
 public:
  static constexpr Param<bool> kHog{"use_hog", true, "HOG features"};
  static constexpr Param<bool> kColorNames{"use_color_names", true, "colour-names features"};
  static constexpr Param<bool> kGray{"use_gray", true, "grey-level feature"};
  static constexpr Param<bool> kSegmentation{"use_segmentation", true, "colour segmentation for the spatial reliability map"};
  static constexpr Param<double> kPadding{"padding", 3.0, "search area, x target size", range(1, 10)};
  static constexpr Param<double> kTemplateSize{"template_size", 200, "template side (px) after scaling", range(16, 1000)};
  static constexpr Param<double> kFilterLr{"filter_lr", 0.02, "filter learning rate", range(0, 1)};
  static constexpr Param<int> kScales{"number_of_scales", 33, "scale-search steps", range(1, 100)};
  static constexpr Param<double> kScaleStep{"scale_step", 1.02, "scale-search factor", range(1, 2)};
  static constexpr Param<double> kPsr{"psr_threshold", 0.035, "lost when the peak-to-sidelobe ratio is below", range(0, 10)};
  static NodeSpec spec() {
    return tracker_spec("trackers.csrt", "OpenCV CSRT correlation-filter tracker", kHog, kColorNames, kGray,
                        kSegmentation, kPadding, kTemplateSize, kFilterLr, kScales, kScaleStep, kPsr);
  }

 protected:
  cv::Ptr<cv::Tracker> make() const override;
};

// Multiple Instance Learning (Babenko 2009), OpenCV's video module.
class MilTracker : public OpenCvTracker {
 public:
  static constexpr Param<double> kInitRadius{"sampler_init_in_radius", 3, "positive-sample radius at start (px)", range(0, 100)};
  static constexpr Param<double> kSearchWin{"sampler_search_win_size", 25, "search window (px)", range(1, 1000)};
  static constexpr Param<double> kTrackRadius{"sampler_track_in_radius", 4, "positive-sample radius while tracking (px)", range(0, 100)};
  static constexpr Param<int> kFeatures{"features", 250, "Haar features", range(1, 10000)};
  static NodeSpec spec() {
    return tracker_spec("trackers.mil", "OpenCV MIL tracker", kInitRadius, kSearchWin, kTrackRadius, kFeatures);
  }

 protected:
  cv::Ptr<cv::Tracker> make() const override;
};

// Minimum Output Sum of Squared Error (Bolme 2010), opencv_contrib legacy; it has no parameters.
class MosseTracker : public OpenCvTracker {
 public:
  static NodeSpec spec() { return tracker_spec("trackers.mosse", "OpenCV MOSSE correlation-filter tracker"); }

 protected:
  cv::Ptr<cv::Tracker> make() const override;
};

}  // namespace skygraph::trackers
