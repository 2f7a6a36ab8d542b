#pragma once

#include <skygraph/skygraph.hpp>

#include "colour.hpp"

namespace skygraph::vision {

// Mean Shift on the back-projection of a colour model: hue for the clothes,
// brightness for the head (two instances). Colour work is restricted to a window
// three times the region. Re-centred on the previous tick's final target, so a
// redetection or a corrected position moves the tracker. Mean Shift keeps its window's
// size; the person's image size changes when the drone climbs (issue 14: a model taken at
// 1.3 m tracked 1047 px boxes at 2.4 m). So the size follows a measurement: the head part
// the radius of the circles it snaps to, the body part the head tracker's size (`scale`),
// else the drone's altitude (`state`) since the model was taken.
// Its ports are the SDK's tracker contract (skygraph/contracts/tracker.hpp), so trackers.* and
// out-of-tree trackers swap in for it; its own process keeps Mean Shift's window.
class MeanShiftTracker : public Node, public TrackerPorts {
 public:
  static constexpr Param<int> kIterations{"iterations", 10, "mean shift iterations per frame", range(1, 100)};
  static constexpr Param<double> kSearch{"search", 3.0, "colour work window, in region sizes", range(1.2, 10)};
  static constexpr Param<bool> kJoint{"joint", true,
                                      "part body: shift on the clothes model's joint colour likelihood "
                                      "(BodyRegion::colours: colours more the shirt's than its surroundings') when it "
                                      "has one; a head keeps its one-channel histogram (false: the one-channel "
                                      "histogram, as the study)"};
  static NodeSpec spec() {
    return skygraph::spec("vision.meanshift", Kind::tracker, "Mean Shift on a colour back-projection", kTrackerContract, kFrame, kInit,
                          kRecenter, kDetections, kScale, kState, kRegion, kPart, kIterations, kSearch, kRecenterMax, kSnap,
                          kSnapScore, kRescale, kJoint);
  }
  void process(Context& ctx) override;

 private:
  void resize(double scale);
  BodyRegion model_;
  cv::Size2f model_size_;  // the model's box size when it was taken
  cv::Rect2f window_;
  bool has_model_ = false;
};

}  // namespace skygraph::vision
