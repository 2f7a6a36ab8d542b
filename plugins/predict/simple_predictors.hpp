// Baselines beside predict.kalman, on the same predictor contract: what does the filter buy?
#pragma once

#include <skygraph/contracts/predictor.hpp>

#include <deque>

namespace skygraph::predict {

// No filter: the measurement passes through; the last position seen is the
// prediction (velocity zero), so a lost target is searched for where it vanished.
class NoPredictor : public Node, public PredictorPorts {
 public:
  static NodeSpec spec() {
    return skygraph::spec("predict.none", Kind::predictor, "No prediction: last position seen", kPredictorContract, kTarget, kOut,
                          kPrediction);
  }
  void process(Context& ctx) override;

 private:
  Target last_;
  bool seen_ = false;
};

// Constant velocity, no filter: the velocity is the average change over the last
// `frames` observations; positions and direction are extrapolated while lost.
class ConstantVelocityPredictor : public Node, public PredictorPorts {
 public:
  static constexpr Param<int> kFrames{"frames", 5, "observations averaged for the velocity", range(2, 100)};
  static constexpr Param<int> kMaxPredict{"max_predict", 15, "stop extrapolating after this many lost frames", at_least(0)};
  static NodeSpec spec() {
    return skygraph::spec("predict.constant_velocity", Kind::predictor, "Constant-velocity extrapolation, no filter",
                          kPredictorContract, kTarget, kOut, kPrediction, kFrames, kMaxPredict);
  }
  void process(Context& ctx) override;

 private:
  std::deque<Target> seen_;  // the last observations, oldest first
  Target last_;              // last output (extrapolated while lost)
  cv::Point2f velocity_{0, 0};
  double turn_ = 0;
};

}  // namespace skygraph::predict
