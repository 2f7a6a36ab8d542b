#pragma once

#include <skygraph/skygraph.hpp>

namespace skygraph::vision {

// The study's head detector: Hough circles in the radius range the altitude
// implies, each scored by how much its brightness histogram looks like the head
// model (black hair by default, or a learned cap). Full frame until there is a
// prediction, then a search region around it.
class HoughHeadDetector : public Node {
 public:
  static constexpr Input<Frame> kFrame{"frame", "BGR image"};
  static constexpr OptionalInput<DroneState> kState{"state", "altitude for the radius range"};
  static constexpr OptionalInput<Prediction> kAround{"around", "search near this position (e.g. predict.kalman@-1)"};
  static constexpr Output<Circles> kHeads{"heads", "candidates, best first (score = similarity to the head model)"};
  static constexpr Param<double> kHeadRadius{"head_radius", 0.105, "head radius (m)", range(0.05, 0.3)};
  static constexpr Param<double> kMargin{"margin", 0.25, "radius range = head_radius * (1 -/+ margin)", range(0, 0.9)};
  static constexpr Param<double> kAltitude{"altitude", 3.0, "altitude (m) when no state input", range(0.3, 30)};
  static constexpr Param<double> kCanny{"canny", 90.0, "Canny high threshold for the edge image", range(1, 500)};
  static constexpr Param<double> kVotes{"votes", 14.0, "accumulator threshold", range(1, 500)};
  static constexpr Param<double> kMinScore{"min_score", 0.6, "drop candidates less similar than this", range(0, 1)};
  static constexpr Param<double> kSearch{"search", 1.5, "search region half-size in head radii x 4 around a prediction", range(0.5, 20)};
  static constexpr Param<std::string> kModel{"model", "black", "head model: black hair, or a cap YAML from skygraph learn-cap"};
  // HOUGH_GRADIENT_ALT (OpenCV 4.3+), a second detector to compare with: sub-pixel
  // edges, and a circle-perfectness threshold in place of the accumulator count.
  static constexpr Param<std::string> kMethod{"method", "gradient", "Hough variant", one_of("gradient|gradient_alt")};
  static constexpr Param<double> kPerfectness{"perfectness", 0.7, "gradient_alt: how round a circle must be", range(0.01, 1)};
  static constexpr Param<int> kMax{"max", 8, "at most this many candidates", range(1, 100)};
  static NodeSpec spec() {
    return skygraph::spec("vision.hough_head", Kind::detector, "Hough-circle heads scored against a head colour model",
                          kFrame, kState, kAround, kHeads, kHeadRadius, kMargin, kAltitude, kCanny, kVotes, kMinScore,
                          kSearch, kModel, kMethod, kPerfectness, kMax);
  }
  void open(const RunInfo& run) override;
  void process(Context& ctx) override;

 private:
  cv::Mat model_;  // value histogram (black) or hue histogram (cap)
  int channel_ = 2;
};

}  // namespace skygraph::vision
