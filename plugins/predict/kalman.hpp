#pragma once

#include <Eigen/Dense>

#include <skygraph/contracts/predictor.hpp>

#include <deque>

namespace skygraph::predict {

// The study's Kalman filter: state (x, y, theta, dx, dy, dtheta), constant
// velocity, H observes (x, y, theta), the velocity part seeded from the average
// change over the last 5 observations. Corrects while the target is seen,
// predicts while it is lost; angles wrap.
class KalmanPredictor : public Node, public PredictorPorts {
 public:
  static constexpr Param<double> kQPos{"q_pos", 1.0, "process noise, position (px^2)", range(0, 1e6)};
  static constexpr Param<double> kQVel{"q_vel", 0.3, "process noise, velocity (px^2/frame^2)", range(0, 1e6)};
  static constexpr Param<double> kQAng{"q_angle", 2.0, "process noise, direction (deg^2)", range(0, 1e6)};
  static constexpr Param<double> kQTurn{"q_turn", 0.1, "process noise, turn rate (deg^2/frame^2)", range(0, 1e6)};
  static constexpr Param<double> kRPos{"r_pos", 4.0, "measurement noise, position (px^2)", range(1e-6, 1e6)};
  // vision.direction measures the torso without the arms (they swung the shoulder line
  // ±10° with the stride) and blends in the head vector: light smoothing is enough. It
  // lags a sharp turn; the gate below restarts the direction once the turn persists.
  static constexpr Param<double> kRAng{"r_angle", 60.0, "measurement noise, direction (deg^2)", range(1e-6, 1e6)};
  static constexpr Param<double> kGateAng{"gate_angle", 25.0,
                                          "direction innovations beyond this are outliers (deg); 180 = off",
                                          range(1, 180)};
  static constexpr Param<int> kGateFrames{"gate_frames", 3,
                                          "this many outliers in a row are a real turn: restart the direction",
                                          range(1, 1000)};
  // People walk straight or turn for a second, not at a steady rate: a turn rate that
  // decays each frame follows a turn without carrying on past its end (1: constant rate).
  static constexpr Param<double> kTurnDamping{"turn_damping", 0.7,
                                              "turn rate kept from one frame to the next (1: constant, the study's)",
                                              range(0, 1)};
  // A person moves a few centimetres between frames; a measurement a large part of a body
  // away is the chain finding the target again (a redetection, a tracker back from someone
  // else), not motion: taken as motion it became a velocity the prediction carried on with
  // (tune outdoors_4m_several_r2: re-found 65 px away, then coasted off at 22 px/frame).
  // Half a body length also caught a shaking camera's real image motion (tune mean of six
  // cells 85.9 -> 83.7 %); one body length: 86.6 %.
  static constexpr Param<double> kGateJump{"gate_jump", 1.0,
                                           "a position innovation beyond this x body length restarts position and velocity "
                                           "there (0: off, the study's)",
                                           range(0, 100)};
  static constexpr Param<int> kSeedFrames{"seed_frames", 5, "observations averaged to seed the velocity", range(2, 100)};
  static constexpr Param<int> kMaxPredict{"max_predict", 15, "stop extrapolating after this many lost frames", at_least(0)};
  // The shoulder line measured in one frame swings with the arms and the mask's noise; the
  // shoulders are square to where a person walks, and the filtered direction is steadier.
  static constexpr Param<bool> kOrientBody{"orient_body", true,
                                           "turn the body box square to the filtered direction (false: the frame's "
                                           "measured shoulder line)"};
  static NodeSpec spec() {
    return skygraph::spec("predict.kalman", Kind::predictor, "6-state constant-velocity Kalman filter", kPredictorContract, kTarget, kOut,
                          kPrediction, kQPos, kQVel, kQAng, kQTurn, kRPos, kRAng, kGateAng, kGateFrames, kGateJump, kTurnDamping, kSeedFrames,
                          kMaxPredict, kOrientBody);
  }
  void process(Context& ctx) override;

  using Vec6 = Eigen::Matrix<double, 6, 1>;
  const Vec6& state() const { return x_; }

 private:
  void init_from_history();
  Vec6 x_ = Vec6::Zero();
  Eigen::Matrix<double, 6, 6> P_ = Eigen::Matrix<double, 6, 6>::Identity() * 100;
  bool ready_ = false;
  int outliers_ = 0;  // direction innovations beyond the gate, in a row
  std::deque<Eigen::Vector3d> history_;
  Target last_;
};

}  // namespace skygraph::predict
