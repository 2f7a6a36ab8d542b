// What every tracker in this family shares with vision.meanshift: the same ports,
// so `--set body.type=trackers.kcf` swaps the method and nothing else.
//
//   class MyTracker : public BoxTracker {
//    public:
//     static NodeSpec spec() { return tracker_spec("trackers.mine", "what it does"); }
//    protected:
//     void start(const cv::Mat& bgr, const cv::Rect& box) override { ... }
//     bool step(const cv::Mat& bgr, cv::Rect& box) override { ...; return found; }
//   };
#pragma once

#include <opencv2/core.hpp>

#include <skygraph/skygraph.hpp>

#include "colour.hpp"

namespace skygraph::trackers {

class BoxTracker : public Node, public vision::HeadSnap, public vision::SizeFollow {
 public:
  static constexpr Input<Frame> kFrame{"frame", "BGR image"};
  static constexpr OptionalInput<BodyRegion> kInit{"init", "a new model and window (from vision.acm_clothes)"};
  static constexpr OptionalInput<Target> kRecenter{"recenter", "the final target of the previous tick (@-1)"};
  static constexpr Output<BodyRegion> kRegion{"region", "tracked region with its model"};
  static constexpr Param<std::string> kPart{"part", "body", "which part of a Target re-centres this tracker", one_of("body|head")};
  static constexpr Param<int> kRecenterMax{"recenter_max_missing", 45, "follow the target's prediction for at most this many lost frames", at_least(0)};
  static constexpr Param<double> kRestart{"restart", 0.25,
                                          "re-centred further than this x region size from the tracker: restart it there",
                                          range(0, 10)};

  void process(Context& ctx) final;

 protected:
  // The common ports and params first, then the method's own.
  template <class... Own>
  static NodeSpec tracker_spec(const char* type, const char* doc, const Own&... own) {
    return skygraph::spec(type, Kind::tracker, doc, kFrame, kInit, kRecenter, kDetections, kScale, kState, kRegion, kPart,
                          kRecenterMax, kRestart, kSnap, kSnapScore, kRescale, own...);
  }
  // (Re)start on `box` (inside the image); `model_` holds the colour model.
  virtual void start(const cv::Mat& bgr, const cv::Rect& box) = 0;
  // Follow into this frame: move `box`; false when the method lost the target.
  virtual bool step(const cv::Mat& bgr, cv::Rect& box) = 0;
  // The rotated box to report; by default the tracked window with the model's size.
  virtual cv::RotatedRect report(const cv::Rect& box) const;

  BodyRegion model_;

 private:
  cv::Rect box_;
  cv::Size2f model_size_;
  double started_scale_ = 1;  // the size scale the method was last (re)started at
  bool started_ = false;
};

}  // namespace skygraph::trackers
