#include "opencv_trackers.hpp"

#include <opencv2/tracking.hpp>
#include <opencv2/tracking/tracking_legacy.hpp>

namespace skygraph::trackers {

void OpenCvTracker::start(const cv::Mat& bgr, const cv::Rect& box) {
  tracker_ = make();
  tracker_->init(bgr, box);
}

bool OpenCvTracker::step(const cv::Mat& bgr, cv::Rect& box) {
  if (!tracker_) return false;
  cv::Rect r = box;
  if (!tracker_->update(bgr, r) || r.area() <= 0) return false;
  box = r;
  return true;
}

cv::Ptr<cv::Tracker> KcfTracker::make() const {
  cv::TrackerKCF::Params p;
  p.detect_thresh = float(param(kDetectThresh));
  p.sigma = float(param(kSigma));
  p.lambda = float(param(kLambda));
  p.interp_factor = float(param(kInterp));
  p.output_sigma_factor = float(param(kOutputSigma));
  p.resize = param(kResize);
  p.max_patch_size = param(kMaxPatch);
  const std::string f = param(kFeatures);
  p.desc_pca = f == "gray" ? 0 : cv::TrackerKCF::CN;  // OpenCV's default: both
  p.desc_npca = f == "cn" ? 0 : cv::TrackerKCF::GRAY;
  return cv::TrackerKCF::create(p);
}

cv::Ptr<cv::Tracker> CsrtTracker::make() const {
  cv::TrackerCSRT::Params p;
  p.use_hog = param(kHog);
  p.use_color_names = param(kColorNames);
  p.use_gray = param(kGray);
  p.use_segmentation = param(kSegmentation);
  p.padding = float(param(kPadding));
  p.template_size = float(param(kTemplateSize));
  p.filter_lr = float(param(kFilterLr));
  p.number_of_scales = param(kScales);
  p.scale_step = float(param(kScaleStep));
  p.psr_threshold = float(param(kPsr));
  return cv::TrackerCSRT::create(p);
}

cv::Ptr<cv::Tracker> MilTracker::make() const {
  cv::TrackerMIL::Params p;
  p.samplerInitInRadius = float(param(kInitRadius));
  p.samplerSearchWinSize = float(param(kSearchWin));
  p.samplerTrackInRadius = float(param(kTrackRadius));
  p.featureSetNumFeatures = param(kFeatures);
  return cv::TrackerMIL::create(p);
}

cv::Ptr<cv::Tracker> MosseTracker::make() const {
  return cv::legacy::upgradeTrackingAPI(cv::legacy::TrackerMOSSE::create());
}

}  // namespace skygraph::trackers
