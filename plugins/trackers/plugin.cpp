// The trackers family: alternatives to vision.meanshift with the same ports.
#include "camshift.hpp"
#include "opencv_trackers.hpp"
#include "template_match.hpp"

SKYGRAPH_PLUGIN(skygraph::trackers::TemplateMatch, skygraph::trackers::CamShiftTracker, skygraph::trackers::KcfTracker,
                skygraph::trackers::CsrtTracker, skygraph::trackers::MilTracker, skygraph::trackers::MosseTracker)
