#include "kalman.hpp"

#include <skygraph/pixel_aspect.hpp>

#include <algorithm>
#include <cmath>

namespace skygraph::predict {

namespace {
// A measurement variance so large the update takes nothing from that component.
constexpr double kIgnored = 1e12;
// A fresh velocity's variance (px^2/frame^2): a walker's image speed is a few px per frame.
constexpr double kFreshVelocity = 4;
}  // namespace

void KalmanPredictor::init_from_history() {
  // Velocity: the average change over the seed frames (angles unwrapped first).
  const auto& h = history_;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (size_t i = 1; i < h.size(); ++i) {
    v.x() += h[i].x() - h[i - 1].x();
    v.y() += h[i].y() - h[i - 1].y();
    v.z() += wrap180(h[i].z() - h[i - 1].z());
  }
  v /= double(h.size() - 1);
  x_ << h.back().x(), h.back().y(), h.back().z(), v.x(), v.y(), v.z();
  P_ = Eigen::Matrix<double, 6, 6>::Identity();
  P_.diagonal() << param(kRPos), param(kRPos), param(kRAng), kFreshVelocity, kFreshVelocity, 25;
  ready_ = true;
}

void KalmanPredictor::process(Context& ctx) {
  const Target& in = ctx.get(kTarget);
  const bool seen = in.present && std::isfinite(in.body.center.x) && std::isfinite(in.body.center.y) &&
                    std::isfinite(in.direction_deg);
  Target out = in;
  if (!ready_) {
    if (seen) {
      history_.emplace_back(in.body.center.x, in.body.center.y, in.direction_deg);
      if (int(history_.size()) >= param(kSeedFrames)) init_from_history();
    } else {
      history_.clear();
    }
    last_ = in;
    ctx.emit(kOut, out);  // not enough to predict yet: pass the measurement on
    return;
  }
  // Predict: F = [[I, I], [0, I]] per frame.
  Eigen::Matrix<double, 6, 6> F = Eigen::Matrix<double, 6, 6>::Identity();
  F.block<3, 3>(0, 3) = Eigen::Matrix3d::Identity();
  F(5, 5) = param(kTurnDamping);
  Eigen::Matrix<double, 6, 6> Q = Eigen::Matrix<double, 6, 6>::Zero();
  Q.diagonal() << param(kQPos), param(kQPos), param(kQAng), param(kQVel), param(kQVel), param(kQTurn);
  const bool extrapolate = in.missing <= param(kMaxPredict);
  if (!extrapolate) x_.tail<3>().setZero();  // lost too long: hold the last estimate
  x_ = F * x_;
  P_ = F * P_ * F.transpose() + Q;
  if (seen) {
    Eigen::Matrix<double, 3, 6> H = Eigen::Matrix<double, 3, 6>::Zero();
    H.block<3, 3>(0, 0) = Eigen::Matrix3d::Identity();
    Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
    R.diagonal() << param(kRPos), param(kRPos), param(kRAng);
    Eigen::Vector3d z(in.body.center.x, in.body.center.y, in.direction_deg);
    Eigen::Vector3d y = z - H * x_;
    y.z() = wrap180(y.z());
    if (std::abs(y.z()) > param(kGateAng)) {
      if (++outliers_ >= param(kGateFrames)) {  // persistent: the target really turned
        x_(2) = z.z(), x_(5) = 0;
        P_.row(2).setZero(), P_.col(2).setZero(), P_.row(5).setZero(), P_.col(5).setZero();
        P_(2, 2) = param(kRAng), P_(5, 5) = 25;
        outliers_ = 0;
      } else {
        R(2, 2) = kIgnored;  // a glitch: keep the direction, still use the position
      }
      y.z() = wrap180(z.z() - x_(2));
    } else {
      outliers_ = 0;
    }
    const double body = std::max(in.body.size.width, in.body.size.height);
    if (param(kGateJump) > 0 && body > 0 && std::hypot(y.x(), y.y()) > param(kGateJump) * body) {
      x_(0) = z.x(), x_(1) = z.y(), x_(3) = 0, x_(4) = 0;
      for (int i : {0, 1, 3, 4}) P_.row(i).setZero(), P_.col(i).setZero();
      P_(0, 0) = P_(1, 1) = param(kRPos), P_(3, 3) = P_(4, 4) = kFreshVelocity;
      y.x() = y.y() = 0;
    }
    const Eigen::Matrix3d S = H * P_ * H.transpose() + R;
    const Eigen::Matrix<double, 6, 3> K = P_ * H.transpose() * S.inverse();
    x_ += K * y;
    P_ = (Eigen::Matrix<double, 6, 6>::Identity() - K * H) * P_;
  }
  x_(2) = wrap360(x_(2));
  if (!x_.allFinite()) {  // never let NaN out: restart from the next observations
    ready_ = false;
    history_.clear();
    ctx.emit(kOut, in);
    return;
  }
  const cv::Point2f c(float(x_(0)), float(x_(1)));
  const Target& ref = seen ? in : last_;
  out.head.center = ref.head.center + (c - ref.body.center);
  out.head.radius = ref.head.radius;
  out.body = cv::RotatedRect(c, ref.body.size, ref.body.angle);
  if (param(kOrientBody)) {
    // OpenCV's angle is clockwise in the image, direction_deg counter-clockwise with y up;
    // the box's longer side is the shoulder line, at direction + 90.
    const bool wide = out.body.size.width >= out.body.size.height;
    if (ref.pixel_aspect == 1) {
      out.body.angle = float(-wrap180(x_(2) + (wide ? 90 : 0)));
    } else {
      // Pixels that are not square: the shoulder line is across the walking direction on the
      // ground, not in the picture, and the box's image size follows its angle.
      const cv::Size2f ground = square_size(out.body, ref.pixel_aspect);
      out.body.angle = float(-wrap180(wide ? image_direction_across(x_(2), ref.pixel_aspect) + 180 : x_(2)));
      out.body.size = image_size(ground, out.body.angle, ref.pixel_aspect);
    }
  }
  out.direction_deg = x_(2);
  if (seen) last_ = out;
  Prediction p;
  p.position = cv::Point2f(float(x_(0) + x_(3)), float(x_(1) + x_(4)));
  p.direction_deg = wrap360(x_(2) + x_(5));
  p.velocity = cv::Point2f(float(x_(3)), float(x_(4)));
  p.predicted_only = !seen;
  ctx.emit(kOut, out);
  ctx.emit(kPrediction, p);
}

}  // namespace skygraph::predict

