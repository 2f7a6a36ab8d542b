// The predictor contract: what makes a predictor drop into the study's chain in place of the
// Kalman filter (`--set kalman.type=my.predictor`): the measured target in, the target the
// chain reports (smoothed; placed by the prediction while lost) and the prediction out.
//
//   class MyPredictor : public sg::Node, public sg::PredictorPorts {
//    public:
//     static sg::NodeSpec spec() {
//       return sg::spec("my.predictor", sg::Kind::predictor, "what it does", sg::kPredictorContract, kTarget, kOut, kPrediction);
//     }
//     void process(sg::Context& ctx) override { ... ctx.emit(kOut, ...); ctx.emit(kPrediction, ...); }
//   };
#pragma once

#include "skygraph/skygraph.hpp"

namespace skygraph {

struct PredictorPorts {
  static constexpr Input<Target> kTarget{"target", "measured target (present or not)"};
  static constexpr Output<Target> kOut{"target", "the target reported: smoothed while seen, where the prediction puts it while lost"};
  static constexpr Output<Prediction> kPrediction{"prediction", "next position, direction and velocity (also while lost)"};
};

inline constexpr const InputDecl* kPredictorInputs[] = {&PredictorPorts::kTarget};
inline constexpr const OutputDecl* kPredictorOutputs[] = {&PredictorPorts::kOut, &PredictorPorts::kPrediction};
inline constexpr ContractDecl kPredictorContract{"predictor", "skygraph/contracts/predictor.hpp", kPredictorInputs, 1,
                                                 kPredictorOutputs, 2};

}  // namespace skygraph
