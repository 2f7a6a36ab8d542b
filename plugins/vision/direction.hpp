#pragma once

#include <skygraph/skygraph.hpp>

namespace skygraph::vision {

// The study's direction (eq. 25-29): the clothes' rotated rectangle gives the
// shoulder line y = kx + b; the head lies on one side of it, which picks the
// walking direction out of the two normals. Position is the body centre.
class Direction : public Node {
 public:
  static constexpr Input<Target> kTarget{"target", "head and body of the target"};
  static constexpr Output<Target> kOut{"target", "with direction_deg (0 = +x, 90 = up, CCW)"};
  static constexpr Param<double> kMinOffset{"min_offset", 1.5, "head-to-shoulder-line distance (px) below which the side is ambiguous", range(0, 100)};
  static constexpr Param<double> kMinElongation{"min_elongation", 1.15, "shoulder / depth ratio below which the axis is ambiguous", range(1, 10)};
  static NodeSpec spec() {
    return skygraph::spec("vision.direction", Kind::utility, "Walking direction from head vs shoulder line", kTarget,
                          kOut, kMinOffset, kMinElongation);
  }
  void process(Context& ctx) override;

 private:
  double last_ = -1;
};

// direction_deg for a shoulder box and a head centre; <0 when ambiguous.
double walking_direction(const cv::RotatedRect& body, cv::Point2f head, double min_offset, double min_elongation,
                         double previous);

}  // namespace skygraph::vision
