// People seen from straight above, walking scripted paths.
#pragma once

#include <opencv2/core.hpp>

#include "scenario.hpp"

namespace skygraph::sim {

// Body measurements (metres) of the top-down figure.
struct Figure {
  static constexpr double kShoulderHalf = 0.22;  // half the shoulder width
  static constexpr double kTorsoHalf = 0.12;     // half the chest depth
  static constexpr double kBodyHalf = 0.26;      // half the clothes' width: shoulders and upper arms
  static constexpr double kHeadForward = 0.05;   // head centre ahead of the shoulder line
  static constexpr double kStride = 1.4;         // metres per full gait cycle
};

class Walker {
 public:
  explicit Walker(const PersonSpec& spec);

  void step(double dt);  // advances along the path

  const PersonSpec& spec() const { return spec_; }
  bool present() const { return t_ >= spec_.start_s; }  // entered the world
  cv::Point2d position() const { return pos_; }        // body centre (shoulder line middle), metres
  double heading_deg() const { return heading_deg_; }  // facing = walking direction, world CCW
  double speed() const { return speed_; }
  bool moving() const { return present() && speed_ > 0.05; }
  double gait_phase() const { return phase_; }
  cv::Point2d head_position() const;

 private:
  PersonSpec spec_;
  std::vector<PathSegment> segs_;
  cv::Point2d pos_;
  double heading_deg_, base_heading_deg_, speed_ = 0, phase_ = 0, t_ = 0, seg_t_ = 0;
  size_t seg_ = 0;
};

// Draws one walker into an image through the affine image ← world map.
void draw_walker(cv::Mat& img, const Walker& w, const cv::Matx23d& img_from_world);
// The walker's outline moved by `offset` metres on the floor, in 255 on a CV_8U mask: its cast shadow.
void draw_silhouette(cv::Mat& mask, const Walker& w, const cv::Matx23d& img_from_world, cv::Point2d offset);

}  // namespace skygraph::sim
