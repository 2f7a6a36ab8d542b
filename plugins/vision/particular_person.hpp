#pragma once

#include <skygraph/skygraph.hpp>

#include "colour.hpp"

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
  static constexpr OptionalInput<Prediction> kPrediction{"prediction", "where the target should be this tick (Kalman, @-1)"};
  static constexpr OptionalInput<DroneState> kState{"state", "the drone's motion: a coasted target keeps its ground velocity"};
  static constexpr Output<Target> kOut{"target", "the particular person's position"};
  static constexpr Param<double> kThClothes{"th_clothes", 7.0, "hue band for clothes pixels", range(1, 90)};
  static constexpr Param<double> kWindow{"window", 2.5, "search window, in body sizes", range(1, 10)};
  static constexpr Param<double> kMaxJump{"max_jump", 30.0, "largest move between frames (px) that is still the same person", range(1, 1000)};
  static constexpr Param<int> kScale{"scale", 2, "label at 1/scale resolution (2: about 3x faster than 1; the torso is still measured at full resolution)", range(1, 4)};
  // Sleeves are about half the chest depth wide: opening by more than that leaves the
  // torso, whose long axis is the shoulder line even while the arms swing.
  static constexpr Param<double> kAxisOpen{"axis_open", 0.0,
                                           "no head known: shoulder axis from the component opened by this x chest depth (0: as labelled)",
                                           range(0, 0.5)};
  static constexpr Param<bool> kTorsoKernel{"torso_kernel", true,
                                            "measure the torso (clothes + head disc) inside an ellipse of its size, arms "
                                            "and legs left out (false: the whole component, as the study)"};
  static constexpr Param<double> kTie{"tie", 0.3, "components within this relative distance count as near ties", range(0, 2)};
  static constexpr Param<double> kHeadBody{"head_body", 0.25,
                                           "head and body further apart than this x body length: one was pulled off",
                                           range(0.05, 2)};
  static constexpr Param<double> kHeadReach{"head_reach", 0.2,
                                            "the head sits at most this x body length from the body's centre (seen from above "
                                            "it is on the shoulders): further, the head tracker slid off and is put back",
                                            range(0.02, 2)};
  static constexpr Param<double> kMerge{"merge", 1.3,
                                        "a component this x the target's usual area is two people touching: coast on the prediction",
                                        range(1.1, 10)};
  static constexpr Param<int> kCoastMax{"coast_max", 8, "longest coast through a merge (frames)", range(0, 1000)};
  static constexpr Param<double> kHeadGate{"head_gate", 0.08,
                                           "while coasting, a head this near (x body length) its predicted place is the target's",
                                           range(0, 2)};
  // auto joins it when the head is not dark (blond, grey, bald, a cap: neither shirt nor the
  // dark mask, it splits the shirt into two shoulder lobes); with dark hair joining moved the
  // body centre towards the head (direction 93.0 -> 89.9 % over the 12 cells).
  static constexpr Param<std::string> kJoinHead{"join_head", "auto",
                                                "join the target's head to its shoulders: auto (when the head is not dark), "
                                                "true (always, e.g. with a cap model) or false",
                                                one_of("auto|true|false")};
  // 0 -> 0.5 on the tuning set: mean of six cells 74.7 -> 78.6 %, direction one cluttered 63.6
  // -> 78.5 % (a shirt striped across the chest: 1.2 -> 91 %); 0.25 gave 76.2.
  static constexpr Param<double> kCloseGaps{"close_gaps", 0.5,
                                            "close the clothes pixels with a disc of this x chest depth before labelling: "
                                            "the bands of a striped or checked shirt are one person (0: as the study)",
                                            range(0, 2)};
  static constexpr Param<int> kDarkV{"dark_value", 70, "pixels this dark (HSV value) count as hair or shade in the person mask",
                                     range(0, 255)};
  static constexpr Param<bool> kContrast{"contrast", true,
                                         "clothes pixels must also be at least as likely the shirt's as the surroundings' "
                                         "joint colour (BodyRegion::colours): a floor of the shirt's hue does not join it "
                                         "(false: hue alone, as the study)"};
  static NodeSpec spec() {
    return skygraph::spec("vision.particular_person", Kind::utility,
                          "Nearest same-clothes component, direction breaks ties, no jumps", kFrame, kTarget, kBody, kLast,
                          kPrediction, kState, kOut, kThClothes, kWindow, kMaxJump, kScale, kAxisOpen, kTorsoKernel, kTie, kHeadBody, kMerge, kCoastMax, kHeadGate, kJoinHead, kCloseGaps, kDarkV, kHeadReach, kContrast);
  }
  void process(Context& ctx) override;

 private:
  double area_ = 0;    // the target's component area while alone (running mean), px at 1/scale
  int odd_ = 0;        // frames in a row whose area was far from the usual one
  int learnt_ = 0;     // frames the usual size was learnt from
  static constexpr int kRelearn = 45, kSettle = 10;
  int coasting_ = 0;
  cv::Point2f offset_;  // where the head usually sits from the body centre (running mean)
  float offset_size_ = 0;  // the body model's size offset_ was measured at
  bool has_offset_ = false;
  EgoMotion ego_;
  cv::Point2d ego_rate_{0, 0};     // the camera's recent image motion per frame
  cv::Point2f coast_pos_, ground_vel_;  // while coasting: where the target is, and its own motion
};

}  // namespace skygraph::vision
