#pragma once

#include <skygraph/skygraph.hpp>

namespace skygraph::vision {

// The study's particular-person judgement for several people in the same
// clothes: label the clothes-coloured components near the target, take the one
// nearest the target's last position, break near ties by agreement with the last
// walking direction, and refuse a jump larger than max_jump (not the same person).
class ParticularPerson : public Node {
 public:
  static constexpr Input<Frame> kFrame{"frame", "BGR image"};
  static constexpr Input<Target> kTarget{"target", "the tracker's judgement this tick"};
  static constexpr Input<BodyRegion> kBody{"body", "the clothes model"};
  static constexpr OptionalInput<Target> kLast{"last", "the final target of the previous tick (@-1)"};
  static constexpr Output<Target> kOut{"target", "the particular person's position"};
  static constexpr Param<double> kThClothes{"th_clothes", 7.0, "hue band for clothes pixels", range(1, 90)};
  static constexpr Param<double> kWindow{"window", 2.5, "search window, in body sizes", range(1, 10)};
  static constexpr Param<double> kMaxJump{"max_jump", 30.0, "largest move between frames (px) that is still the same person", range(1, 1000)};
  static constexpr Param<int> kScale{"scale", 1, "label at 1/scale resolution (2: faster, less exact axis)", range(1, 4)};
  // Sleeves are about half the chest depth wide: opening by more than that leaves the
  // torso, whose long axis is the shoulder line even while the arms swing.
  static constexpr Param<double> kAxisOpen{"axis_open", 0.0,
                                           "shoulder axis from the component opened by this x chest depth (0: as labelled)",
                                           range(0, 0.5)};
  static constexpr Param<double> kTie{"tie", 0.3, "components within this relative distance count as near ties", range(0, 2)};
  static NodeSpec spec() {
    return skygraph::spec("vision.particular_person", Kind::utility,
                          "Nearest same-clothes component, direction breaks ties, no jumps", kFrame, kTarget, kBody, kLast,
                          kOut, kThClothes, kWindow, kMaxJump, kScale, kAxisOpen, kTie);
  }
  void process(Context& ctx) override;
};

}  // namespace skygraph::vision
