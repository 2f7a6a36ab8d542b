// The predict family: the study's Kalman filter and the baselines it is compared with.
#include "kalman.hpp"
#include "simple_predictors.hpp"

SKYGRAPH_PLUGIN(skygraph::predict::KalmanPredictor, skygraph::predict::ConstantVelocityPredictor,
                skygraph::predict::NoPredictor)
