// The control family: one library, its nodes registered here.
#include "calibrate.hpp"
#include "follow.hpp"

SKYGRAPH_PLUGIN(skygraph::control::FollowController, skygraph::control::SpeedCalibration)
