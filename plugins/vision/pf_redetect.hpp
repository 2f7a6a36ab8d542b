#pragma once

#include <skygraph/skygraph.hpp>

namespace skygraph::vision {

// The study's redetection while the target is lost: a particle filter over the
// clothes (state X, Y, U, V, constant velocity; likelihood N(Ed; sigma) of the
// BGR distance to the clothes colour, sigma from the clothes model; particles
// below keep x max likelihood are dropped and the survivors' spread is the body
// region), confirmed by a Hough head next to it. Seeded: reproducible.
// Two additions over the study, both measured on graphs/scenarios/tune (see the params):
// the BGR likelihood is weighed by the clothes model's joint colours (BodyRegion::colours,
// P(shirt | colour) against the surroundings it was learned on), so a floor near the shirt's
// mean colour no longer holds the cloud; and, with at_heads, some of the redrawn particles
// start at Hough head candidates (a detection-driven proposal).
// A present target passes through untouched.
class PfRedetect : public Node {
 public:
  static constexpr Input<Frame> kFrame{"frame", "BGR image"};
  static constexpr Input<Target> kTarget{"target", "the judged target this tick"};
  static constexpr Input<BodyRegion> kBody{"body", "the clothes model"};
  static constexpr OptionalInput<Circles> kHeads{"heads", "Hough head candidates"};
  static constexpr OptionalInput<Target> kLast{"last", "the final target of the previous tick (@-1)"};
  static constexpr Output<Target> kOut{"target", "the target, redetected when it was lost"};
  static constexpr Param<int> kParticles{"particles", 400, "particle count", range(10, 100000)};
  static constexpr Param<double> kSpread{"spread", 12.0, "position noise per frame (px)", range(0, 500)};
  static constexpr Param<double> kKeep{"keep", 0.5, "drop particles below this share of the best likelihood", range(0, 1)};
  static constexpr Param<double> kMinLikelihood{"min_likelihood", 0.3, "best likelihood needed to believe the clothes are seen", range(0, 1)};
  static constexpr Param<double> kHeadDistance{"head_distance", 1.0, "head within this many body sizes of the clothes", range(0, 10)};
  // The cloud follows the last evidence; a target that comes back into the picture
  // elsewhere (or a cloud that drifted out of it) needs a few particles everywhere.
  static constexpr Param<double> kInject{"inject", 0.1,
                                         "share of particles redrawn anywhere in the image each frame", range(0, 1)};
  static constexpr Param<bool> kJoint{"joint", true,
                                      "weigh the BGR likelihood by the model's joint colours (min(1, P(shirt|colour)/0.5))"};
  // Off by default: 0.2 lifted the tuning set's one-person tracking (outdoors 60 -> 71 %) but
  // took the other same-clothes walker in closed loop (sync sim_follow, 5 profiles x 11
  // courses x 3 seeds: 124 episodes against 128 at 0).
  static constexpr Param<double> kAtHeads{"at_heads", 0.0,
                                          "share of the redrawn particles placed around Hough head candidates", range(0, 1)};
  // Off by default: on tune the mean of six cells went 74.7 -> 74.0 / 76.1 / 73.8 at 0.2 / 0.35 /
  // 0.5, each swing one sequence's; closed loop, the sluggish drone kept 22 of 33 episodes at 0.2
  // (20 off), the other profiles the same.
  static constexpr Param<double> kAtHeadMass{"at_head_mass", 0.0,
                                             "when the whole cloud is too spread or far from a head: confirm at the head "
                                             "holding more than this share of the kept particles' weight (0: off)",
                                             range(0, 1)};
  static constexpr Param<bool> kSpreadHeads{"spread_heads", true,
                                            "a cloud spread wider than a body (the clothes colour is everywhere): confirm at "
                                            "the one head candidate with clothes-like particles within reach (not when another "
                                            "head has any)"};
  // A head candidate was on the target in 678 tune frames where the chain had no one (the cloud on
  // clutter); on: 558, tune six-cell mean 85.7 -> 85.8 %, unseen 75.2 -> 77.2 %, sync sim_follow
  // 150 -> 155 of 165 episodes (the sluggish drone's sudden turn: the head seen for 40 frames, the cloud
  // on the floor). Its rival rule at a quarter of the clothes' likelihood in place of half: the same.
  static constexpr Param<bool> kDressedHeads{"dressed_heads", true,
                                             "the cloud confirms at no head: confirm at the one head candidate wearing the "
                                             "clothes (their likelihood round it as high as a confirming cloud's; not when "
                                             "another head shows half as much)"};
  // People in the same clothes differ in hair, caps, bald heads: the head the target was tracked
  // with says which of them a cloud on those clothes may confirm at. Off by default: on tune the
  // six-cell mean went 85.8 -> 85.7 / 85.0 % at 3 / 2 (outdoors_4m_several_r1 78.5 -> 93.6 %, but
  // outdoors_4m_several_r3 33.3 -> 14.4 %: a head tracker off the head learns a shoulder). With the
  // head snap at 3 radii (fewer heads off): tune 89.3 -> 89.6 at 3 (that sequence 0.41 -> 0.62), but
  // unseen 77.6 -> 77.3 (cluttered_3m_one_r1, one person, 0.27 -> 0.14): still off.
  static constexpr Param<double> kSameHead{"same_head", 0.0,
                                           "confirm only at a head whose colour (Lab, lightness counted half) is within "
                                           "this many of its spreads (+8) of the target's own head, learned while it "
                                           "was tracked (0: any head)",
                                           range(0, 100)};
  static NodeSpec spec() {
    return skygraph::spec("vision.pf_redetect", Kind::redetector, "Particle-filter clothes + Hough head redetection",
                          kFrame, kTarget, kBody, kHeads, kLast, kOut, kParticles, kSpread, kKeep, kMinLikelihood,
                          kHeadDistance, kInject, kJoint, kAtHeads, kAtHeadMass, kSpreadHeads, kDressedHeads, kSameHead);
  }
  void open(const RunInfo& run) override { rng_ = cv::RNG(run.seed ? run.seed : 0x5eed); }
  void process(Context& ctx) override;

  struct Particle { float x, y, u, v, w; };
  const std::vector<Particle>& particles() const { return p_; }

 private:
  void learn_head(const cv::Mat& bgr, const Circle& head);
  bool same_head(const cv::Mat& bgr, const Circle& head) const;
  cv::RNG rng_;
  std::vector<Particle> p_;
  bool active_ = false;
  cv::Vec3d head_lab_;  // the tracked target's head colour (8-bit Lab) and spread
  double head_spread_ = 0;
  bool head_known_ = false;
};

}  // namespace skygraph::vision
