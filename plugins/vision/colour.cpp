#include "colour.hpp"

#include <opencv2/imgproc.hpp>
#include <skygraph/camera.hpp>

#include <algorithm>
#include <cmath>

namespace skygraph::vision {

cv::Rect clip(const cv::Rect& r, const cv::Size& s) { return r & cv::Rect(0, 0, s.width, s.height); }

DiscColour disc_colour(const cv::Mat& bgr, cv::Point2f c, float r) {
  DiscColour d;
  const int R = std::max(2, cvRound(0.75f * r));
  const cv::Rect box = clip(cv::Rect(cvRound(c.x) - R, cvRound(c.y) - R, 2 * R + 1, 2 * R + 1), bgr.size());
  if (box.area() < 9) return d;
  cv::Mat disc = cv::Mat::zeros(box.size(), CV_8U), lab;
  cv::circle(disc, cv::Point(cvRound(c.x) - box.x, cvRound(c.y) - box.y), R, 255, cv::FILLED);
  if (cv::countNonZero(disc) < 9) return d;
  cv::cvtColor(bgr(box), lab, cv::COLOR_BGR2Lab);
  cv::Scalar m, sd;
  cv::meanStdDev(lab, m, sd, disc);
  d.lab = {m[0], m[1], m[2]};
  d.spread = std::sqrt(sd[0] * sd[0] + sd[1] * sd[1] + sd[2] * sd[2]);
  d.ok = true;
  return d;
}

cv::Rect around(cv::Point2f c, float hw, float hh, const cv::Size& s) {
  return clip(cv::Rect(cvRound(c.x - hw), cvRound(c.y - hh), cvRound(2 * hw), cvRound(2 * hh)), s);
}

cv::Mat hue_mask(const cv::Mat& hsv) {
  cv::Mat ch[3], sv;
  cv::split(hsv, ch);
  cv::multiply(ch[1], ch[2], sv, 1, CV_32S);
  return (ch[1] >= kTrustS) & (sv >= kTrustSV);
}

cv::Mat histogram(const cv::Mat& hsv, const cv::Mat& mask, int channel) {
  const int bins = channel == 0 ? kHueBins : kValueBins;
  const float range[] = {0, channel == 0 ? 180.f : 256.f};
  const float* ranges[] = {range};
  cv::Mat hist;
  cv::calcHist(&hsv, 1, &channel, mask, hist, 1, &bins, ranges);
  cv::normalize(hist, hist, 0, 255, cv::NORM_MINMAX);
  return hist;
}

cv::Mat back_project(const cv::Mat& hsv, const cv::Mat& hist, int channel) {
  const float range[] = {0, channel == 0 ? 180.f : 256.f};
  const float* ranges[] = {range};
  cv::Mat bp;
  cv::calcBackProject(&hsv, 1, &channel, hist, bp, ranges);
  if (channel == 0) bp &= hue_mask(hsv);
  return bp;
}

void discriminate(BodyRegion& r, const cv::Mat& hsv, const cv::Mat& around) {
  if (r.histogram.empty() || cv::countNonZero(around) < 16) return;
  cv::Mat bg = histogram(hsv, around, r.channel), obj = r.histogram.clone();
  // As probabilities, then P(object | colour) with equal priors; a colour the surroundings
  // never show keeps its full weight.
  obj /= std::max(1e-6, cv::sum(obj)[0]);
  bg /= std::max(1e-6, cv::sum(bg)[0]);
  cv::Mat post = obj / (obj + bg + 1e-9);
  post.setTo(0, obj <= 1e-9);
  // Colours of the object only, weighted: the object's own mass still matters (a rare
  // stray bin must not outweigh its main colour).
  cv::Mat w = post.mul(r.histogram);
  double mx = 0;
  cv::minMaxLoc(w, nullptr, &mx);
  if (mx > 0) r.histogram = w * (255.0 / mx);
}

namespace {
cv::Mat joint_histogram(const cv::Mat& hsv, const cv::Mat& mask) {
  const int sizes[] = {kJointH, kJointS, kJointV}, channels[] = {0, 1, 2};
  const float h[] = {0, 180}, sv[] = {0, 256};
  const float* ranges[] = {h, sv, sv};
  cv::Mat hist;
  cv::calcHist(&hsv, 1, channels, mask, hist, 3, sizes, ranges);
  return hist;
}
// [1 2 1] along each axis (hue wraps round red), then normalised to sum 1.
cv::Mat smooth_joint(const cv::Mat& in) {
  cv::Mat a = in.clone(), b = cv::Mat::zeros(in.dims, in.size.p, CV_32F);
  const int n[] = {kJointH, kJointS, kJointV};
  for (int axis = 0; axis < 3; ++axis) {
    b.setTo(0);
    for (int i = 0; i < kJointH; ++i)
      for (int j = 0; j < kJointS; ++j)
        for (int k = 0; k < kJointV; ++k) {
          int idx[] = {i, j, k};
          const float mid = a.at<float>(idx);
          float sum = 2 * mid, w = 2;
          for (int d : {-1, 1}) {
            int q[] = {i, j, k};
            q[axis] += d;
            if (axis == 0) q[0] = (q[0] + kJointH) % kJointH;
            else if (q[axis] < 0 || q[axis] >= n[axis]) continue;
            sum += a.at<float>(q), w += 1;
          }
          b.at<float>(idx) = sum / w;
        }
    std::swap(a, b);
  }
  const double total = cv::sum(a)[0];
  if (total > 0) a /= total;
  return a;
}
}  // namespace

cv::Mat joint_likelihood(const cv::Mat& hsv, const cv::Mat& object, const cv::Mat& around) {
  if (cv::countNonZero(object) < 16 || cv::countNonZero(around) < 16) return {};
  const cv::Mat o = smooth_joint(joint_histogram(hsv, object)), b = smooth_joint(joint_histogram(hsv, around));
  // A small pseudo-count: a colour neither showed has no opinion (0.5), and a trace of one
  // is not certainty.
  constexpr float kPrior = 1.f / (kJointH * kJointS * kJointV);
  cv::Mat lik = (o + kPrior) / (o + b + 2 * kPrior);
  return lik * 255.0;
}

cv::Mat joint_back_project(const cv::Mat& hsv, const cv::Mat& colours) {
  if (!joint_model(colours)) return cv::Mat(hsv.size(), CV_8U, cv::Scalar(128));
  const int channels[] = {0, 1, 2};
  const float h[] = {0, 180}, sv[] = {0, 256};
  const float* ranges[] = {h, sv, sv};
  cv::Mat bp;
  cv::calcBackProject(&hsv, 1, channels, colours, bp, ranges);
  return bp;
}

cv::Mat clothes_pixels(const cv::Mat& hsv, const BodyRegion& model, double tol) {
  cv::Mat m = hue_band(hsv, model.model_value, tol);
  if (!model.histogram.empty() && model.channel == 0) m |= back_project(hsv, model.histogram, 0) >= 128;
  // A floor of the shirt's hue is not the shirt: its other two channels tell (when learned).
  if (joint_model(model.colours)) m &= joint_back_project(hsv, model.colours) >= 128;
  return m;
}

double main_mode(const cv::Mat& hist, int channel) {
  cv::Point mx;
  cv::minMaxLoc(hist, nullptr, nullptr, nullptr, &mx);
  const double width = (channel == 0 ? 180.0 : 256.0) / hist.rows;
  return (mx.y + 0.5) * width;
}

double hue_distance(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 180.0);
  return std::min(d, 180.0 - d);
}

double hue_centre(const cv::Mat& hsv, const cv::Mat& mask, double hue, double tol) {
  const cv::Rect box = cv::boundingRect(mask);  // the shirt, not the whole frame
  if (box.empty()) return hue;
  const cv::Mat part = hsv(box), near = hue_band(part, hue, tol) & mask(box);
  double sum = 0;
  int n = 0;
  for (int y = 0; y < near.rows; ++y)
    for (int x = 0; x < near.cols; ++x)
      if (near.at<uchar>(y, x)) {
        double d = part.at<cv::Vec3b>(y, x)[0] - hue;  // signed, across the wrap at 180
        d -= 180 * std::round(d / 180);
        sum += d, ++n;
      }
  return n < 12 ? hue : std::fmod(hue + sum / n + 180, 180.0);
}

cv::Mat hue_band(const cv::Mat& hsv, double hue, double tol) {
  const double lo = hue - tol, hi = hue + tol;
  cv::Mat m;
  cv::inRange(hsv, cv::Scalar(std::max(0.0, lo), 0, 0), cv::Scalar(std::min(179.0, hi), 255, 255), m);
  if (lo < 0 || hi > 179) {  // the band wraps around red
    cv::Mat w;
    if (lo < 0) cv::inRange(hsv, cv::Scalar(180 + lo, 0, 0), cv::Scalar(179, 255, 255), w);
    else cv::inRange(hsv, cv::Scalar(0, 0, 0), cv::Scalar(hi - 180, 255, 255), w);
    m |= w;
  }
  return m & hue_mask(hsv);
}

cv::Mat open_disc(const cv::Mat& mask, double radius) {
  if (radius < 1) return mask.clone();
  cv::Mat d, core, rest, out;
  cv::distanceTransform(mask, d, cv::DIST_L2, cv::DIST_MASK_3);  // erosion: inside by >= radius
  core = d >= radius;
  cv::Mat inv = ~core;
  cv::distanceTransform(inv, rest, cv::DIST_L2, cv::DIST_MASK_3);  // dilation of the core by radius
  out = rest < radius;
  return out & mask;
}

cv::Mat close_disc(const cv::Mat& mask, double radius) {
  if (radius < 1) return mask.clone();
  cv::Mat d, grown, e;
  cv::distanceTransform(~mask, d, cv::DIST_L2, cv::DIST_MASK_3);  // dilation: within radius of the mask
  grown = d <= radius;
  cv::distanceTransform(grown, e, cv::DIST_L2, cv::DIST_MASK_3);  // erosion of that: every pixel within radius grown
  return e > radius;
}

cv::RotatedRect moment_box(const cv::Mat& mask) {
  const cv::Moments m = cv::moments(mask, true);
  if (m.m00 < 5) return {};
  const double cx = m.m10 / m.m00, cy = m.m01 / m.m00;
  const double a = m.mu20 / m.m00, b = m.mu11 / m.m00, c = m.mu02 / m.m00;
  const double t = std::sqrt(std::max(0.0, (a - c) * (a - c) / 4 + b * b));
  const double l1 = (a + c) / 2 + t, l2 = std::max(0.0, (a + c) / 2 - t);
  const double angle = 0.5 * std::atan2(2 * b, a - c) * 180 / CV_PI;  // major axis, image coordinates
  return cv::RotatedRect(cv::Point2f(float(cx), float(cy)), cv::Size2f(float(4 * std::sqrt(l1)), float(4 * std::sqrt(l2))),
                         float(angle));
}

cv::RotatedRect shoulder_box(const cv::Mat& mask, double torso_px) {
  cv::RotatedRect box = moment_box(mask);
  if (box.size.area() <= 0) return box;
  cv::Mat core = cv::Mat::zeros(mask.size(), CV_8U);
  cv::circle(core, box.center, cvRound(torso_px * 0.85), 255, cv::FILLED);
  const cv::RotatedRect axis = moment_box(mask & core);
  if (axis.size.area() > 0) box.angle = axis.angle, box.size = axis.size;
  return box;
}

cv::RotatedRect torso_pose(const cv::Mat& mask, cv::RotatedRect torso, int iterations) {
  const cv::Rect all(0, 0, mask.cols, mask.rows);
  for (int i = 0; i < iterations; ++i) {
    const cv::Rect roi = torso.boundingRect() & all;
    if (roi.area() == 0) break;
    cv::Mat kernel = cv::Mat::zeros(roi.size(), CV_8U);
    cv::ellipse(kernel, cv::RotatedRect(torso.center - cv::Point2f(roi.tl()), torso.size, torso.angle), cv::Scalar(255),
                cv::FILLED);
    const cv::RotatedRect seen = moment_box(mask(roi) & kernel);
    if (seen.size.area() <= 0) break;
    const cv::Point2f c = seen.center + cv::Point2f(roi.tl());
    // The kernel's long side is its width; the moments' major axis may come either way.
    float a = seen.size.width >= seen.size.height ? seen.angle : seen.angle + 90.f;
    const float turn = std::remainder(a - torso.angle, 180.f);
    const bool still = cv::norm(c - torso.center) < 0.05 && std::abs(turn) < 0.1f;
    torso.center = c;
    torso.angle += turn;
    if (still) break;
  }
  return torso;
}

void ground_disc(cv::Mat& m, cv::Point c, int radius, double aspect, int value) {
  if (aspect == 1) return cv::circle(m, c, radius, value, cv::FILLED);
  cv::ellipse(m, cv::RotatedRect(cv::Point2f(c), cv::Size2f(2.f * float(radius), 2.f * float(radius * aspect)), 0), value, cv::FILLED);
}

cv::RotatedRect with_model_size(const cv::RotatedRect& m, const cv::RotatedRect& model, double aspect) {
  return with_model_size(m, square_size(model, aspect), aspect);
}

cv::RotatedRect with_model_size(const cv::RotatedRect& m, cv::Size2f sq, double aspect) {
  const bool wide = m.size.width >= m.size.height;
  const float W = std::max(sq.width, sq.height), H = std::min(sq.width, sq.height);
  const float angle = m.angle + (wide ? 0.f : 90.f);
  return cv::RotatedRect(m.center, image_size(cv::Size2f(W, H), angle, aspect), angle);
}

void describe(BodyRegion& r, const cv::Mat& bgr, const cv::Mat& hsv, const cv::Mat& mask, int channel) {
  r.channel = channel;
  r.histogram = histogram(hsv, mask, channel);
  r.model_value = main_mode(r.histogram, channel);
  cv::Scalar mean, sd;
  cv::meanStdDev(bgr, mean, sd, mask);
  r.mean_bgr = mean;
  r.sigma_bgr = std::sqrt(sd[0] * sd[0] + sd[1] * sd[1] + sd[2] * sd[2]);
}

double px_per_m(double altitude_m, int image_width) { return kBottomCamera.px_per_m_x(altitude_m, image_width); }

double px_per_m_y(double altitude_m, int image_height) { return kBottomCamera.px_per_m_y(altitude_m, image_height); }

cv::Point2d EgoMotion::step(const DroneState& s, double time_s, cv::Size image) {
  const double alt = s.altitude_m;
  const double sx = px_per_m(alt, image.width), sy = px_per_m_y(alt, image.height);
  const cv::Point2d tilt(std::tan(s.roll_deg * CV_PI / 180), std::tan(s.pitch_deg * CV_PI / 180));
  cv::Point2d d(0, 0);
  if (last_time_ >= 0) {
    const double dt = std::clamp(time_s - last_time_, 0.0, 0.5);
    const cv::Point2d dtilt = (tilt - last_tilt_) * alt;
    d = cv::Point2d(sx * (s.vy_mps * dt - dtilt.x), -sy * (s.vx_mps * dt + dtilt.y));
    if (!std::isfinite(d.x) || !std::isfinite(d.y)) d = {0, 0};
  }
  last_tilt_ = tilt;
  last_time_ = time_s;
  total_ += d;
  return d;
}

double head_radius_px(double radius_m, double altitude_m, int image_width) {
  return radius_m * px_per_m(altitude_m, image_width);
}

}  // namespace skygraph::vision
