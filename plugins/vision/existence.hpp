#pragma once

#include <skygraph/skygraph.hpp>

namespace skygraph::vision {

// The study's existence judgement (eq. 15/16): the target is there when enough
// pixels in the head window are as dark as the head (within th_head) and enough
// in the clothes window have the clothes hue (within th_clothes). Otherwise the
// missing count N grows.
// With `acquired` connected, the clothes bar also adapts to the shirt: the share measured on
// the frame the model was acquired, times min_body_relative, if that is lower than min_body.
// A shirt with stripes of the floor's colour fills a fixed 30 % of its window with its main
// colour on no frame (tune/outdoors_3m_one_r2: 15-23 %, judged lost on 401 of 580 frames).
class Existence : public Node {
 public:
  static constexpr Input<Frame> kFrame{"frame", "BGR image"};
  static constexpr Input<BodyRegion> kHead{"head", "tracked head region and model"};
  static constexpr Input<BodyRegion> kBody{"body", "tracked clothes region and model"};
  static constexpr OptionalInput<BodyRegion> kAcquired{
      "acquired", "the clothes model on the tick it was (re)acquired (vision.acm_clothes body): the bar adapts to it"};
  static constexpr Output<Target> kTarget{"target", "present/lost, head, body, missing count"};
  static constexpr Param<double> kThHead{"th_head", 45.0, "TH_h: brightness tolerance around the head model", range(1, 255)};
  static constexpr Param<double> kThClothes{"th_clothes", 7.0, "TH_c: hue tolerance around the clothes model", range(1, 90)};
  static constexpr Param<double> kMinHead{"min_head", 0.35, "share of head-window pixels that must match", range(0, 1)};
  static constexpr Param<double> kMinBody{"min_body", 0.30, "share of clothes-window pixels that must match", range(0, 1)};
  static constexpr Param<bool> kSkipHead{"skip_head", true,
                                         "the clothes window leaves out the head's disc (it covers the torso's middle "
                                         "from above; false: the study's whole window)"};
  static constexpr Param<bool> kContrast{"contrast", true,
                                         "a pixel matches only if its joint colour is at least as likely the region's as "
                                         "its surroundings' (BodyRegion::colours, learned at acquisition): a floor of the "
                                         "shirt's hue is not the shirt (false: the study's one-channel test)"};
  // 0.5 and 0.7 on the tuning set: tracking mean of six cells 71.4 and 70.7 % (67.1 without;
  // measured with pf_redetect at_heads 0.2).
  static constexpr Param<double> kMinBodyRelative{
      "min_body_relative", 0.5,
      "with `acquired`: the clothes share needed is at most this fraction of the share on the acquisition frame "
      "(never below 0.05; 0: min_body only)",
      range(0, 1)};
  static NodeSpec spec() {
    return skygraph::spec("vision.existence", Kind::utility, "Target present or lost, and the missing count N", kFrame,
                          kHead, kBody, kAcquired, kTarget, kThHead, kThClothes, kMinHead, kMinBody, kMinBodyRelative,
                          kSkipHead, kContrast);
  }
  void process(Context& ctx) override;

 private:
  int missing_ = 0;
  double acquired_share_ = -1;  // the clothes share on the acquisition frame; < 0: none yet
};

}  // namespace skygraph::vision
