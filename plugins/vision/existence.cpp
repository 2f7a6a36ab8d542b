#include "existence.hpp"

#include <opencv2/imgproc.hpp>

#include "colour.hpp"

namespace skygraph::vision {

void Existence::process(Context& ctx) {
  const Frame& f = ctx.get(kFrame);
  const BodyRegion& head = ctx.get(kHead);
  const BodyRegion& body = ctx.get(kBody);
  // Share of the window's pixels that match, leaving out those under `skip` (a disc).
  auto share = [&](const cv::RotatedRect& box, double scale, const std::function<bool(const cv::Vec3b&)>& match,
                   cv::Point2f skip = {}, float skip_r = 0) {
    const cv::Rect r = around(box.center, box.size.width * float(scale) / 2, box.size.height * float(scale) / 2, f.image.size());
    if (r.area() == 0) return 0.0;
    cv::Mat hsv;
    cv::cvtColor(f.image(r), hsv, cv::COLOR_BGR2HSV);
    int n = 0, counted = 0;
    for (int y = 0; y < hsv.rows; ++y)
      for (int x = 0; x < hsv.cols; ++x) {
        if (skip_r > 0 && cv::norm(cv::Point2f(float(r.x + x), float(r.y + y)) - skip) < skip_r) continue;
        ++counted;
        n += match(hsv.at<cv::Vec3b>(y, x));
      }
    return counted > 0 ? double(n) / counted : 0.0;
  };
  const double vh = head.model_value, hc = body.model_value, th = param(kThHead), tc = param(kThClothes);
  static const cv::Mat kNone;
  // A clothes pixel must be at least as likely the shirt's as the surroundings' colour. A head
  // pixel is refused only when its colour is clearly the surroundings' (3 to 1): a head is a
  // few dozen pixels, and hair often has the colour of the arms beside it (at 128 on the tuning
  // set: 61.6 instead of 62.9 %, mean of six tracking cells; dark hair over dark bare arms lost).
  constexpr int kBodyAsLikely = 128, kHeadClearly = 64;
  const bool contrast = param(kContrast);
  const cv::Mat& head_colours = contrast ? head.colours : kNone;
  const cv::Mat& body_colours = contrast ? body.colours : kNone;
  // The head window is the inner part of the head; the clothes window the torso box.
  // Hair: brightness within TH_h of the head's; a cap: its hue.
  const double head_share = share(head.box, 0.7, [&](const cv::Vec3b& p) {
    return (head.channel == 2 ? std::abs(p[2] - vh) <= th : (hue_trusted(p) && hue_distance(p[0], vh) <= tc)) &&
           joint_at(head_colours, p) >= kHeadClearly;
  });
  const cv::RotatedRect upright(body.box.center, cv::Size2f(std::min(body.box.size.width, body.box.size.height),
                                                            std::min(body.box.size.width, body.box.size.height)), 0);
  // Seen from above the head covers the middle of the torso: its disc is not clothes to find.
  const double body_share = share(upright, 1.0, [&](const cv::Vec3b& p) {
    return hue_trusted(p) && hue_distance(p[0], hc) <= tc && joint_at(body_colours, p) >= kBodyAsLikely;
  }, head.box.center, param(kSkipHead) ? head.box.size.width / 2 : 0.f);  // small windows: a per-pixel test is cheaper than building masks
  // The trackers start on the acquired model this tick: its share here is what this shirt gives.
  if (ctx.try_get(kAcquired)) acquired_share_ = body_share;
  double min_body = param(kMinBody);
  if (acquired_share_ >= 0 && param(kMinBodyRelative) > 0)
    min_body = std::min(min_body, std::max(0.05, param(kMinBodyRelative) * acquired_share_));
  Target t;
  t.present = head_share >= param(kMinHead) && body_share >= min_body;
  missing_ = t.present ? 0 : missing_ + 1;
  t.missing = missing_;
  t.head = Circle{head.box.center, head.box.size.width / 2, float(head_share)};
  t.body = body.box;
  t.pixel_aspect = body.pixel_aspect;
  ctx.emit(kTarget, t);
}

}  // namespace skygraph::vision
