#include "calibrate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <sstream>

namespace skygraph::control {

namespace {
constexpr const char* kAxisNames[4] = {"lateral", "forward", "vertical", "yaw"};
double wall() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
}  // namespace

SpeedCalibration::Fit SpeedCalibration::fit(const std::vector<Point>& pts) {
  // Speed against |stick| is a line past the dead zone: v = g (s - dz). Least squares on
  // (|stick|, |speed|) of the points that moved; dz where the line meets zero (never negative).
  Fit f;
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, lag = 0;
  for (const auto& p : pts) {
    const double x = std::abs(p.stick), y = std::abs(p.speed);
    if (!(y > 0.02)) continue;
    n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y, lag += p.lag;
  }
  if (n == 0) return f;
  if (n == 1 || std::abs(n * sxx - sx * sx) < 1e-12) {
    f.gain = sy / sx;
  } else {
    f.gain = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    const double b = (sy - f.gain * sx) / n;  // v = g s + b  =>  dz = -b / g
    f.dead_zone = f.gain > 0 ? std::clamp(-b / f.gain, 0.0, 0.5) : 0;
    // A drone with a minimum speed (b > 0, the study's curve): no dead zone, the intercept.
    if (b > 0) f.min_speed = b, f.dead_zone = 0;
  }
  f.lag = lag / n;
  return f;
}

void SpeedCalibration::open(const RunInfo& run) {
  out_ = run.output_file(param(kOut));
  std::stringstream a(param(kAxes));
  for (std::string w; std::getline(a, w, ',');) {
    const auto* it = std::find(std::begin(kAxisNames), std::end(kAxisNames), w);
    if (it == std::end(kAxisNames)) throw Error("param 'axes': unknown axis '" + w + "' (lateral, forward, vertical, yaw)");
    axes_.push_back(int(it - std::begin(kAxisNames)));
  }
  std::stringstream st(param(kSticks));
  for (std::string w; std::getline(st, w, ',');) {
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end || !(v > 0 && v <= 1)) throw Error("param 'sticks': '" + w + "' is not a stick value in (0, 1]");
    sticks_.push_back(v);
  }
  if (axes_.empty() || sticks_.empty()) throw Error("params 'axes' and 'sticks' must each name at least one");
  pulse_ = param(kPulse);
}

double SpeedCalibration::measured(int axis, const DroneState& s, double t) {
  // Speeds from navdata: vx (forward), vy (right); the altitude's and the heading's rates.
  double v = NAN;
  const double dt = t - prev_t_;
  if (axis == 0) v = s.vy_mps;
  else if (axis == 1) v = s.vx_mps;
  else if (axis == 2 && dt > 0) v = (s.altitude_m - prev_alt_) / dt;
  else if (axis == 3 && dt > 0) v = wrap180(s.yaw_deg - prev_yaw_) / dt;
  return v;
}

void SpeedCalibration::fail(const std::string& why) {
  if (phase_ == Phase::failed) return;
  phase_ = Phase::failed;
  why_ = why;
  std::cerr << "calibrate: " << why << ": landing\n";
}

void SpeedCalibration::process(Context& ctx) {
  const DroneState& s = ctx.get(kState);
  const Frame* f = ctx.try_get(kFrame);
  const double t = f && std::isfinite(f->time_s) ? f->time_s : wall();
  if (!std::isfinite(t0_)) t0_ = t, phase_t_ = t;
  Command c;
  c.state = "calibrate";
  const double in_phase = t - phase_t_;
  // Failsafes first, in any phase once started.
  if (phase_ != Phase::wait && phase_ != Phase::done && phase_ != Phase::failed) {
    if (!s.flying) fail("the drone stopped flying");
    else if (s.battery_pct < param(kMinBattery)) fail("battery " + std::to_string(int(s.battery_pct)) + " %");
    else if (s.altitude_m < 0.5 * param(kMinAltitude)) fail("too low (" + std::to_string(s.altitude_m) + " m)");
    else if (cv::norm(travel_) > param(kRoom) / 2) fail("travelled " + std::to_string(cv::norm(travel_)) + " m, more than half the room");
  }
  if (std::isfinite(last_t_) && t > last_t_) {  // the travel, integrated from navdata
    const double dt = std::min(t - last_t_, 0.5);
    travel_ += cv::Point2d(s.vy_mps, s.vx_mps) * dt;
  }
  last_t_ = t;
  switch (phase_) {
    case Phase::wait:
      if (s.flying && s.altitude_m >= param(kMinAltitude) && s.battery_pct >= param(kMinBattery)) {
        std::cerr << "calibrate: flying at " << s.altitude_m << " m, battery " << s.battery_pct << " %: pulses start\n";
        phase_ = Phase::settle, phase_t_ = t, travel_ = {};
      } else if (in_phase > param(kWaitFlying)) {
        phase_ = Phase::failed;
        why_ = s.flying ? "the drone is flying below min_altitude (" + std::to_string(s.altitude_m) + " m)"
                        : "the drone is not flying (take off first, or pass --takeoff)";
        std::cerr << "calibrate: " << why_ << "\n";
      } else if (!s.flying && param(kTakeoff)) {
        c.action = Command::Action::takeoff;
      } else if (s.flying && param(kTakeoff)) {
        c.gaz = 0.5f;  // up to min_altitude
      } else {
        c.action = Command::Action::hover;
      }
      break;
    case Phase::settle:
      c.action = Command::Action::hover;
      if (in_phase >= param(kSettle)) {
        if (axis_i_ >= axes_.size()) {
          write();
          phase_ = Phase::done;
          break;
        }
        phase_ = Phase::pulse, phase_t_ = t, sign_ = 1, samples_.clear();
      }
      break;
    case Phase::pulse:
    case Phase::back: {
      const int axis = axes_[axis_i_];
      const double stick = sticks_[stick_i_] * sign_ * (phase_ == Phase::back ? -1 : 1);
      // PCMD signs: roll + right, pitch - forward, gaz + up, yaw + clockwise.
      float* out[4] = {&c.roll, &c.pitch, &c.gaz, &c.yaw};
      *out[axis] = float(axis == 1 ? -stick : stick);
      const double v = measured(axis, s, t);
      if (phase_ == Phase::pulse && std::isfinite(v)) samples_.emplace_back(in_phase, v);
      if (in_phase >= pulse_) {
        if (phase_ == Phase::pulse) {
          // The speed it settled at: the mean over the pulse's last third; the lag: when it first reached 63 % of it.
          double sum = 0;
          int n = 0;
          for (const auto& [ts, sv] : samples_)
            if (ts >= pulse_ * 2 / 3) sum += sv, ++n;
          const double steady = n ? sum / n : 0;
          double lag = pulse_;
          for (const auto& [ts, sv] : samples_)
            if (std::abs(sv) >= 0.63 * std::abs(steady)) {
              lag = ts;
              break;
            }
          points_[size_t(axis)].push_back({stick, steady, lag});
          std::cerr << "calibrate: " << kAxisNames[axis] << " stick " << stick << " -> " << steady
                    << (axis == 3 ? " deg/s" : " m/s") << " (63 % after " << lag << " s)\n";
          phase_ = Phase::back, phase_t_ = t;
        } else {
          phase_ = Phase::settle, phase_t_ = t;
          // A fast drone covers the room in one long pulse: the next stick's pulse is cut so it
          // travels at most a quarter of the room (never under 3 lags, for the speed to settle).
          const auto& pts = points_[size_t(axis)];
          const bool next_axis = ++stick_i_ >= sticks_.size();
          if (next_axis) stick_i_ = 0, ++axis_i_, pulse_ = param(kPulse);
          else if (axis < 2 && !pts.empty() && std::abs(pts.back().stick) > 0) {
            const double v = std::abs(pts.back().speed / pts.back().stick) * sticks_[stick_i_];
            if (v * pulse_ > param(kRoom) / 4) pulse_ = std::max({0.5, 3 * pts.back().lag, param(kRoom) / 4 / v});
          }
        }
      }
      break;
    }
    case Phase::done:
      c.action = Command::Action::hover;
      ctx.emit(kCommand, c);
      return ctx.end_of_stream();
    case Phase::failed:
      c.action = Command::Action::land;
      c.state = "land";
      ctx.emit(kCommand, c);
      return ctx.end_of_stream();
  }
  prev_alt_ = s.altitude_m, prev_yaw_ = s.yaw_deg, prev_t_ = t;
  ctx.emit(kCommand, c);
}

void SpeedCalibration::write() {
  OutputFile o(out_);
  o << "# skygraph calibrate: stick pulses of " << param(kPulse) << " s at " << param(kSticks)
    << "; speeds from navdata. control.follow reads it: --set follow.profile=" << out_.filename().string() << "\n";
  for (int a : axes_) {
    const Fit fit = SpeedCalibration::fit(points_[size_t(a)]);
    o << kAxisNames[a] << ": { gain: " << fit.gain << ", dead_zone: " << fit.dead_zone << ", min_speed: " << fit.min_speed
      << ", lag: " << fit.lag << ", points: [";
    bool first = true;
    for (const auto& p : points_[size_t(a)]) o << (first ? "" : ", ") << "[" << p.stick << ", " << p.speed << "]", first = false;
    o << "] }  # " << (a == 3 ? "deg/s" : "m/s") << " per unit of stick past the dead zone\n";
  }
  o.close();
  written_ = true;
  std::cerr << "calibrate: wrote " << out_.string() << "\n";
}

void SpeedCalibration::close() {
  if (!written_ && phase_ != Phase::done)
    throw Error("calibration did not finish" + (why_.empty() ? std::string(" (the drone's stream ended)") : ": " + why_));
}

}  // namespace skygraph::control
