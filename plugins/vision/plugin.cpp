// The vision family: the study's image-processing thread, one node per step.
#include "acm_clothes.hpp"
#include "cap_model_node.hpp"
#include "direction.hpp"
#include "existence.hpp"
#include "hough_head.hpp"
#include "meanshift.hpp"
#include "particular_person.hpp"
#include "pf_redetect.hpp"
#include "working_size.hpp"

SKYGRAPH_PLUGIN(skygraph::vision::HoughHeadDetector, skygraph::vision::AcmClothes, skygraph::vision::MeanShiftTracker,
                skygraph::vision::Existence, skygraph::vision::ParticularPerson, skygraph::vision::PfRedetect,
                skygraph::vision::Direction, skygraph::vision::CapModelNode, skygraph::vision::WorkingSize,
                skygraph::vision::ToPicture)
