#include "nodes.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <iostream>

#include "test_pattern.hpp"

namespace skygraph::util {

void DarkBlob::process(Context& ctx) {
  const Frame& f = ctx.get(kFrame);
  cv::Mat grey, mask, labels, stats, centroids;
  cv::cvtColor(f.image, grey, cv::COLOR_BGR2GRAY);
  cv::threshold(grey, mask, param(kThreshold), 255, cv::THRESH_BINARY_INV);
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = -1, best_area = param(kMinArea) - 1;
  for (int i = 1; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) > best_area) best_area = stats.at<int>(best = i, cv::CC_STAT_AREA);
  Target t;
  if (best > 0) {
    t.present = true;
    t.head.center = cv::Point2f(float(centroids.at<double>(best, 0)), float(centroids.at<double>(best, 1)));
    t.head.radius = float(std::sqrt(best_area / CV_PI));
    t.head.score = 1;
    missing_ = 0;
  } else {
    ++missing_;
  }
  t.missing = missing_;
  ctx.emit(kTarget, t);
}

void TrackError::open(const RunInfo& run) {
  path_ = run.output_file(param(kFile)).string();
  csv_.open(path_);
  csv_ << "frame,true_x,true_y,x,y,error_px,hit\n";
}

void TrackError::process(Context& ctx) {
  const GroundTruth& gt = ctx.get(kTruth);
  const PersonTruth* truth = nullptr;
  for (const auto& p : gt.people)
    if (p.is_target && p.visible) truth = &p;
  if (!truth) return;
  ++frames_;
  const Target* t = ctx.try_get(kTarget);
  csv_ << gt.frame << ',' << truth->head.center.x << ',' << truth->head.center.y << ',';
  if (t && t->present) {
    const double e = cv::norm(t->head.center - truth->head.center);
    ++found_;
    const bool hit = e <= truth->head.radius;  // the design's head-detection criterion
    hits_ += hit;
    sum_err_ += e;
    max_err_ = std::max(max_err_, e);
    csv_ << t->head.center.x << ',' << t->head.center.y << ',' << e << ',' << hit << '\n';
  } else {
    csv_ << ",,,0\n";
  }
  csv_.check();
}

void TrackError::close() {
  if (!csv_.is_open()) return;
  csv_.close();
  if (frames_ > 0)
    std::cerr << "track_error: " << hits_ << "/" << frames_ << " frames within the true radius (SR "
              << double(hits_) / double(frames_) << "), mean error " << sum_err_ / double(std::max<std::int64_t>(found_, 1))
              << " px, max " << max_err_ << " px -> " << path_ << "\n";
}

}  // namespace skygraph::util

SKYGRAPH_PLUGIN(skygraph::util::TestPattern, skygraph::util::Passthrough, skygraph::util::DarkBlob,
                skygraph::util::TrackError)
