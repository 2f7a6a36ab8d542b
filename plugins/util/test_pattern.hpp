#pragma once

#include <skygraph/skygraph.hpp>

#include <opencv2/core.hpp>

namespace skygraph::util {

// A seeded synthetic camera: a dark disc (a "head") crossing a textured floor
// along a Lissajous path, with its exact position as ground truth. The stand-in
// for a camera until real sources exist; `still` repeats one frame (benchmarks).
class TestPattern : public Node {
 public:
  static constexpr Output<Frame> kFrame{"frame", "rendered BGR image"};
  static constexpr Output<GroundTruth> kTruth{"truth", "where the disc really is"};
  static constexpr Param<int> kWidth{"width", 640, "image width (px)", range(16, 8192)};
  static constexpr Param<int> kHeight{"height", 480, "image height (px)", range(16, 8192)};
  static constexpr Param<int> kFrames{"frames", 300, "frames before end of stream (0: endless)", at_least(0)};
  static constexpr Param<double> kRadius{"radius", 20.0, "disc radius (px)", range(1, 500)};
  static constexpr Param<double> kNoise{"noise", 6.0, "sensor noise sigma (grey levels)", range(0, 100)};
  static constexpr Param<bool> kStill{"still", false, "emit the same frame every tick (no rendering cost)"};
  static NodeSpec spec() {
    return skygraph::spec("util.test_pattern", Kind::source, "Synthetic frames of a moving dark disc, with ground truth",
                          kFrame, kTruth, kWidth, kHeight, kFrames, kRadius, kNoise, kStill);
  }

  void open(const RunInfo& run) override;
  void process(Context& ctx) override;

 private:
  cv::Mat floor_, still_;
  cv::RNG rng_;
};

}  // namespace skygraph::util
