#include "test_pattern.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace skygraph::util {

void TestPattern::open(const RunInfo& run) {
  rng_ = cv::RNG(run.seed ? run.seed : 1);
  const int w = param(kWidth), h = param(kHeight);
  // A blue-grey floor with soft blotches: texture, but nothing as dark as the disc.
  floor_.create(h, w, CV_8UC3);
  floor_.setTo(cv::Scalar(170, 140, 110));
  for (int i = 0; i < 40; ++i) {
    cv::Point c(rng_.uniform(0, w), rng_.uniform(0, h));
    int shade = rng_.uniform(-30, 30);
    cv::circle(floor_, c, rng_.uniform(10, 60), cv::Scalar(170 + shade, 140 + shade, 110 + shade), cv::FILLED);
  }
  cv::GaussianBlur(floor_, floor_, cv::Size(0, 0), 4);
}

void TestPattern::process(Context& ctx) {
  const std::int64_t t = ctx.tick();
  const int frames = param(kFrames);
  if (frames > 0 && t >= frames) return ctx.end_of_stream();
  if (param(kStill) && !still_.empty()) {
    ctx.emit(kFrame, Frame{still_, t, double(t) / 30.0});
    return;
  }
  const int w = param(kWidth), h = param(kHeight);
  const double r = param(kRadius);
  const double a = double(t) / 30.0;
  const cv::Point2f c(float(w / 2.0 + 0.35 * w * std::sin(0.7 * a)), float(h / 2.0 + 0.3 * h * std::sin(1.1 * a)));
  cv::Mat img = floor_.clone();
  cv::circle(img, cv::Point(cvRound(c.x * 16), cvRound(c.y * 16)), cvRound(r * 16), cv::Scalar(25, 25, 30), cv::FILLED,
             cv::LINE_AA, 4);
  if (param(kNoise) > 0) {
    cv::Mat noise(img.size(), CV_16SC3);
    rng_.fill(noise, cv::RNG::NORMAL, 0, param(kNoise));
    cv::Mat img16;
    img.convertTo(img16, CV_16SC3);
    img16 += noise;
    img16.convertTo(img, CV_8UC3);
  }
  if (param(kStill)) still_ = img;
  GroundTruth truth;
  truth.frame = t;
  PersonTruth p;
  p.person_id = 1;
  p.is_target = true;
  p.visible = true;
  p.moving = true;
  p.head = Circle{c, float(r), 1.0f};
  const double dx = 0.35 * w * 0.7 * std::cos(0.7 * a), dy = 0.3 * h * 1.1 * std::cos(1.1 * a);
  p.direction_deg = wrap360(std::atan2(-dy, dx) * 180.0 / CV_PI);
  truth.people.push_back(p);
  ctx.emit(kFrame, Frame{img, t, double(t) / 30.0});
  ctx.emit(kTruth, std::move(truth));
}

}  // namespace skygraph::util
