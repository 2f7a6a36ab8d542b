#pragma once

#include <skygraph/skygraph.hpp>

#include "colour.hpp"

#include <deque>

namespace skygraph::vision {

// The study's direction (eq. 25-29): the clothes' rotated rectangle gives the
// shoulder line y = kx + b; the head lies on one side of it, which picks the
// walking direction out of the two normals. Position is the body centre.
//
// Beyond the study: the shoulder line swings with the arms and the head-side test
// flips on noisy masks, while people walk where they face. With the drone's state
// connected (its velocity undoes the camera's own motion) the ground motion of the
// body over the last few frames picks the side and is blended with the shape.
class Direction : public Node {
 public:
  static constexpr Input<Target> kTarget{"target", "head and body of the target"};
  static constexpr OptionalInput<Frame> kFrame{"frame", "image (its size and time scale the drone's motion)"};
  static constexpr OptionalInput<DroneState> kState{"state", "drone velocity and altitude: enables the motion cue"};
  static constexpr Output<Target> kOut{"target", "with direction_deg (0 = +x, 90 = up, CCW)"};
  static constexpr Param<double> kMinOffset{"min_offset", 1.5, "head-to-shoulder-line distance (px) below which the side is ambiguous", range(0, 100)};
  static constexpr Param<double> kMinElongation{"min_elongation", 1.15, "shoulder / depth ratio below which the axis is ambiguous", range(1, 10)};
  // Measured on the tuning set (every appearance factor drawn), direction success, mean of the
  // six cells: 0 -> 0.2 gave 21 -> 28 %, and later, with better heads, 0.2 -> 0.6 gave 37 -> 43 %.
  static constexpr Param<double> kMotionWeight{"motion_weight", 0.6,
                                               "weight of the motion direction against the shoulder line; it also picks "
                                               "the side (0: the study's shape only)",
                                               range(0, 1)};
  // The head sits ahead of the shoulders' centre and does not swing with them: the vector
  // to it points the way the person walks, with noise that is white rather than periodic.
  static constexpr Param<double> kHeadWeight{"head_weight", 0.15,
                                             "weight of the body-centre-to-head vector against the shoulder line (0: the study's)",
                                             range(0, 1)};
  static constexpr Param<int> kMotionFrames{"motion_frames", 6, "frames over which the ground motion is measured",
                                            range(2, 60)};
  static constexpr Param<double> kMinSpeed{"min_speed", 0.3,
                                           "ground speed (m/s) below which the target counts as standing", range(0, 10)};
  static constexpr Param<bool> kStaticCamera{"static_camera", false,
                                             "no state connected: trust image motion as ground motion"};
  // Which cue is good depends on the person: a backpack of the shirt's colour or bare arms
  // turn the shoulder line along the walk, swinging with the stride (tune simple_4m_several_r2:
  // shape 38 deg off on average, motion 3). The cue that changes more from frame to frame is
  // the noisier one: each is weighted by the inverse of its recent jitter.
  static constexpr Param<bool> kAdaptive{"adaptive", true,
                                         "weigh shape and motion by the inverse of their jitter over the last frames "
                                         "(their change over jitter_frames, squared, averaged over about a stride), "
                                         "never less motion than motion_weight, which holds until both are known (false: motion_weight always)"};
  static constexpr Param<int> kJitterFrames{"jitter_frames", 5, "adaptive: frames between the two readings a jitter compares",
                                            range(1, 60)};
  static NodeSpec spec() {
    return skygraph::spec("vision.direction", Kind::utility, "Walking direction from head vs shoulder line", kTarget,
                          kFrame, kState, kOut, kMinOffset, kMinElongation, kMotionWeight, kHeadWeight, kMotionFrames, kMinSpeed,
                          kStaticCamera, kAdaptive, kJitterFrames);
  }
  void process(Context& ctx) override;

 private:
  double motion_direction(Context& ctx, const Target& t);
  double motion_weight(double shape, double motion);
  double last_ = -1;
  // Adaptive weighting: each cue's recent readings (<0: none) and mean squared jitter (<0: unknown).
  std::deque<double> shapes_, motions_;
  double shape_jitter_ = -1, motion_jitter_ = -1;
  // Body centre minus the camera's accumulated ego-motion, per frame (pixels).
  std::deque<std::pair<double, cv::Point2d>> ground_;  // (time, point)
  EgoMotion ego_;
};

// direction_deg for a shoulder box and a head centre; <0 when ambiguous. `aspect`: the
// picture's pixel aspect (packets.hpp).
double walking_direction(const cv::RotatedRect& body, cv::Point2f head, double min_offset, double min_elongation,
                         double previous, double aspect = 1);

// The shoulder-line direction `shape` (or <0) and the motion direction `motion` (or <0)
// into one: motion picks the side of the shoulder line, then they are averaged.
double fuse_directions(double shape, double motion, double motion_weight);

}  // namespace skygraph::vision
