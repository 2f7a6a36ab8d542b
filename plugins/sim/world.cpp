#include "world.hpp"

#include <skygraph/angles.hpp>
#include <skygraph/camera.hpp>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <map>

namespace skygraph::sim {

namespace {
constexpr double kDeg = CV_PI / 180;

DronePose start_pose(const Scenario& s) {
  DronePose p;
  p.z = s.drone_altitude_m.value_or(s.altitude_m);
  p.yaw_deg = s.drone_yaw_deg;
  if (s.drone_start) p.xy = *s.drone_start;
  else
    for (const auto& person : s.people)
      if (person.target) p.xy = person.start;
  return p;
}

}  // namespace

CameraModel CameraModel::study(int w, int h, bool square) {
  CameraModel c;
  c.width = w, c.height = h;
  c.fx = kBottomCamera.fx(w);
  c.fy = square ? c.fx : kBottomCamera.fy(h);
  c.cx = w / 2.0, c.cy = h / 2.0;
  return c;
}

cv::Matx23d CameraModel::img_from_world(cv::Point2d c, double yaw_deg, double h) const {
  const double y = yaw_deg * kDeg, s = std::sin(y), co = std::cos(y);
  const double ax = fx / h, ay = fy / h;
  // u = cx + ax * (P - c)·right,  v = cy - ay * (P - c)·forward;  right = (sin, -cos), forward = (cos, sin)
  return {ax * s, -ax * co, cx - ax * (s * c.x - co * c.y), -ay * co, -ay * s, cy + ay * (co * c.x + s * c.y)};
}

Command ScriptedOperator::decide(double t, const DroneModel& drone, std::optional<cv::Point2d> target, double dt) {
  const DronePose& d = drone.pose();
  Command c;
  c.state = "operator";
  const double Td = 4.0;  // the pilot's aim wanders slowly
  for (double* x : {&drift_.x, &drift_.y}) *x += -*x / Td * dt + 0.25 * std::sqrt(2 * dt / Td) * rng_.gaussian(1.0);
  c.gaz = float(std::clamp(0.6 * (altitude_ - d.z), -0.3, 0.3));
  cv::Point2d want;  // (roll, -pitch) the pilot would like to hold
  if (target) {
    seen_.emplace_back(t, *target);
    while (seen_.size() > 2 && seen_[1].first <= t - lag_s_ - 0.5) seen_.pop_front();
    // What the pilot saw lag_s ago, and how fast it was moving then.
    auto at = [&](double when) {
      for (auto it = seen_.rbegin(); it != seen_.rend(); ++it)
        if (it->first <= when) return it->second;
      return seen_.front().second;
    };
    const cv::Point2d p = at(t - lag_s_), p0 = at(t - lag_s_ - 0.5);
    const cv::Point2d vel = (p - p0) / 0.5;
    const cv::Point2d err = p + vel * lag_s_ + drift_ - d.xy;  // anticipate by the reaction time
    cv::Point2d v = vel + err * 0.8;                            // follow the walk, close the gap
    if (std::hypot(err.x, err.y) < deadband_m_ && std::hypot(vel.x, vel.y) < 0.2) v = {};
    const double yaw = d.yaw_deg * kDeg;
    const double vf = v.dot({std::cos(yaw), std::sin(yaw)}), vr = v.dot({std::sin(yaw), -std::cos(yaw)});
    // Stick deflection for a speed: the inverse of the drone's own speed map.
    want = {drone.stick_for(0, vr, max_cmd_), drone.stick_for(0, vf, max_cmd_)};
  }
  // Thumbs move the sticks at a limited rate.
  const double step = thumb_rate_ * dt;
  last_.x += std::clamp(want.x - last_.x, -step, step);
  last_.y += std::clamp(want.y - last_.y, -step, step);
  c.roll = float(last_.x);
  c.pitch = float(-last_.y);
  return c;
}

World::World(Scenario s, std::uint64_t seed)
    : scenario_(std::move(s)),
      seed_(seed ? seed : scenario_.seed),
      camera_(CameraModel::study(scenario_.width, scenario_.height, scenario_.imaging.square_pixels)),
      ground_(scenario_.ground_photo.empty() ? GroundTexture(scenario_.ground, seed_)
                                             : GroundTexture(scenario_.ground_photo, scenario_.ground_photo_width_m)),
      drone_(start_pose(scenario_), scenario_.wind, seed_, scenario_.profile),
      operator_(seed_, scenario_.altitude_m),
      rng_(seed_ * 2654435761u + 1) {
  for (const auto& p : scenario_.people) people_.emplace_back(p);
  ground_.set_tint(scenario_.imaging.ground_hue_shift, scenario_.imaging.ground_saturation);
  const Imaging& im = scenario_.imaging;
  if (im.light_gradient > 0) {  // light falling off towards one side and the corners
    light_ = cv::Mat(scenario_.height, scenario_.width, CV_32FC3);
    const double a = double(seed_ % 360) * kDeg;
    for (int y = 0; y < light_.rows; ++y)
      for (int x = 0; x < light_.cols; ++x) {
        const double u = (x - light_.cols / 2.0) / light_.cols, v = (y - light_.rows / 2.0) / light_.rows;
        const float g = float(1 - im.light_gradient * (0.5 + u * std::cos(a) + v * std::sin(a) + 0.8 * (u * u + v * v)) / 1.5);
        light_.at<cv::Vec3f>(y, x) = cv::Vec3f(g, g, g);
      }
  }
  if (im.blur_px >= 1) {  // a line kernel: motion blur along one direction
    const int n = int(std::ceil(im.blur_px)) | 1;
    blur_kernel_ = cv::Mat::zeros(n, n, CV_32F);
    const double a = im.blur_angle_deg * kDeg;
    cv::line(blur_kernel_, cv::Point2d(n / 2.0 - std::cos(a) * im.blur_px / 2, n / 2.0 - std::sin(a) * im.blur_px / 2),
             cv::Point2d(n / 2.0 + std::cos(a) * im.blur_px / 2, n / 2.0 + std::sin(a) * im.blur_px / 2), cv::Scalar(1), 1, cv::LINE_AA);
    blur_kernel_ /= std::max(1e-6, cv::sum(blur_kernel_)[0]);
  }
  // Sensor noise: two precomputed planes (positive / negative part) sampled at a
  // random offset each frame, instead of drawing 900k Gaussians per frame.
  const int W = scenario_.width + 64, H = scenario_.height + 64;
  cv::Mat n(H, W, CV_32FC3);
  rng_.fill(n, cv::RNG::NORMAL, 0, scenario_.noise);
  cv::Mat pos = cv::max(n, 0), neg = cv::max(-n, 0);
  pos.convertTo(noise_pos_, CV_8UC3);
  neg.convertTo(noise_neg_, CV_8UC3);
  navdata_ = measure();
}

void World::command(const Command& c) {
  std::lock_guard lk(cmd_mu_);
  // The link's latency: a command reaches the motors latency_s after it was sent.
  pending_.emplace_back(time_s() + drone_.profile().latency_s, c);
  if (pending_.size() > 1000) pending_.pop_front();
}

void World::configure(const std::string& key, double value) {
  std::lock_guard lk(cmd_mu_);
  configs_.emplace_back(key, value);  // applied by step(), on the world's own thread
}

void World::put_down() {
  Command off;
  off.action = Command::Action::emergency;
  drone_.command(off);
  std::lock_guard lk(cmd_mu_);
  pending_.clear();
  navdata_ = measure();
}

void World::step() {
  const double dt = 1.0 / scenario_.fps;
  const double t = time_s();
  if (pilot_ == Pilot::operator_) {
    std::optional<cv::Point2d> target;
    for (const auto& w : people_)
      if (w.spec().target && w.present()) target = w.position();
    drone_.command(operator_.decide(t, drone_, target, dt));
  } else if (pilot_ == Pilot::external) {
    std::optional<Command> c;
    {
      std::lock_guard lk(cmd_mu_);
      while (!pending_.empty() && pending_.front().first <= t + 1e-9) {
        c = pending_.front().second;
        pending_.pop_front();
      }
    }
    if (c) drone_.command(*c);  // a controller's last command holds until the next
  } else {
    drone_.command(Command{});
  }
  drone_.step(dt);
  for (auto& w : people_) w.step(dt);
  ++frame_;
  // Navdata is a sample of the drone's estimate at its own rate (15 Hz demo), not every frame.
  std::lock_guard lk(cmd_mu_);
  for (const auto& [k, v] : configs_) drone_.configure(k, v);
  configs_.clear();
  if (time_s() + 1e-9 >= next_navdata_s_) {
    navdata_ = measure();
    next_navdata_s_ = time_s() + 1.0 / drone_.profile().navdata_hz;
  }
}

cv::Matx23d World::view() const {
  const DronePose& p = drone_.pose();
  const double h = std::max(p.z, 0.3);  // on the floor the lens still sees a little
  const double yaw = p.yaw_deg * kDeg;
  const cv::Point2d fwd(std::cos(yaw), std::sin(yaw)), right(std::sin(yaw), -std::cos(yaw));
  // Nose down (negative pitch) points the bottom camera backwards; right roll points it left.
  const cv::Point2d centre = p.xy + fwd * (h * std::tan(p.pitch_deg * kDeg)) - right * (h * std::tan(p.roll_deg * kDeg));
  return camera_.img_from_world(centre, p.yaw_deg, h);
}

double World::head_radius_px(double r) const {
  const double h = std::max(drone_.pose().z, 0.3);
  return r * 0.5 * (camera_.fx + camera_.fy) / h;
}

cv::Mat World::render() {
  cv::Mat img(scenario_.height, scenario_.width, CV_8UC3);
  const cv::Matx23d A = view();
  ground_.render(img, A);
  const Imaging& im = scenario_.imaging;
  if (im.shadow_strength > 0) {  // cast shadows on the floor, soft at the edge
    cv::Mat sh = cv::Mat::zeros(img.size(), CV_8U);
    const double az = im.sun_azimuth_deg * kDeg;
    for (const auto& w : people_)
      draw_silhouette(sh, w, A, cv::Point2d(std::cos(az), std::sin(az)) * (im.shadow_length * w.spec().look.scale));
    const double soft = im.shadow_softness_m * camera_.fx / std::max(drone_.pose().z, 0.3);
    if (soft >= 8) {
      // A wide blur is smooth at a coarser grid: blurred there and brought back, it costs a
      // few ms where the full-size kernel (6 sigma: 800 taps at 1280x720) cost 180 ms a frame.
      const double f = soft / 4;
      cv::Mat small;
      cv::resize(sh, small, cv::Size(std::max(1, cvRound(sh.cols / f)), std::max(1, cvRound(sh.rows / f))), 0, 0, cv::INTER_AREA);
      cv::GaussianBlur(small, small, cv::Size(0, 0), 4);
      cv::resize(small, sh, sh.size(), 0, 0, cv::INTER_LINEAR);
    } else if (soft >= 0.5) {
      cv::GaussianBlur(sh, sh, cv::Size(0, 0), soft);
    }
    cv::Mat keep;
    sh.convertTo(keep, CV_8U, -im.shadow_strength, 255);  // 255 - strength * shadow
    cv::Mat keep3;
    cv::cvtColor(keep, keep3, cv::COLOR_GRAY2BGR);
    cv::multiply(img, keep3, img, 1.0 / 255);
  }
  for (const auto& w : people_) draw_walker(img, w, A);
  const double t = time_s();
  // Light and camera: level, white balance, auto-exposure steps, uneven light.
  double level = im.gain;
  if (im.exposure_step > 0) {
    const auto slot = std::uint64_t(t / im.exposure_period_s);
    cv::RNG step(seed_ * 31 + slot * 977 + 5);
    level *= 1 + im.exposure_step * step.uniform(-1.0, 1.0);
  }
  if (level != 1 || im.white_balance != cv::Vec3d(1, 1, 1))
    cv::multiply(img, cv::Scalar(level * im.white_balance[0], level * im.white_balance[1], level * im.white_balance[2]), img);
  if (!light_.empty()) {
    cv::Mat f;
    img.convertTo(f, CV_32FC3);
    cv::multiply(f, light_, f);
    f.convertTo(img, CV_8UC3);
  }
  if (scenario_.exposure_drift > 0) {
    const double g = 1 + scenario_.exposure_drift * (0.7 * std::sin(2 * CV_PI * t / 20 + double(seed_ % 7)) +
                                                     0.3 * std::sin(2 * CV_PI * t / 3.7));
    img.convertTo(img, -1, g, 0);
  }
  // Motion blur along the faster shake axis over a 1/60 s exposure.
  const cv::Point2d rate = drone_.shake_rate();
  const double bx = std::abs(rate.x) * kDeg * camera_.fx / 60, by = std::abs(rate.y) * kDeg * camera_.fy / 60;
  const int k = int(std::round(std::max(bx, by)));
  if (k >= 2) cv::blur(img, img, bx > by ? cv::Size(k + 1, 1) : cv::Size(1, k + 1));
  if (!blur_kernel_.empty()) cv::filter2D(img, img, -1, blur_kernel_);
  if (scenario_.noise > 0) {
    const int ox = rng_.uniform(0, 64), oy = rng_.uniform(0, 64);
    const cv::Rect r(ox, oy, img.cols, img.rows);
    cv::add(img, noise_pos_(r), img);
    cv::subtract(img, noise_neg_(r), img);
  }
  if (im.jpeg_quality > 0) {  // what an MJPEG / low-bitrate stream leaves: blocks, ringing, colour bleeding
    std::vector<uchar> buf;
    cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, im.jpeg_quality});
    img = cv::imdecode(buf, cv::IMREAD_COLOR);
  }
  return img;
}

GroundTruth World::truth() const {
  GroundTruth gt;
  gt.frame = frame_;
  gt.time_s = time_s();
  const DronePose& d = drone_.pose();
  gt.drone_x_m = d.xy.x, gt.drone_y_m = d.xy.y, gt.drone_z_m = d.z, gt.drone_yaw_deg = d.yaw_deg;
  const cv::Matx23d A = view();
  for (int k = 0; k < 6; ++k) gt.view[size_t(k)] = A.val[k];
  gt.has_view = true;
  auto px = [&](cv::Point2d w) {
    return cv::Point2f(float(A(0, 0) * w.x + A(0, 1) * w.y + A(0, 2)), float(A(1, 0) * w.x + A(1, 1) * w.y + A(1, 2)));
  };
  for (const auto& w : people_) {
    PersonTruth p;
    p.person_id = w.spec().id;
    p.is_target = w.spec().target;
    p.moving = w.moving();
    const cv::Point2f head = px(w.head_position());
    p.head = Circle{head, float(head_radius_px(w.spec().head_radius_m)), 1};
    p.visible = w.present() && head.x >= 0 && head.y >= 0 && head.x < scenario_.width && head.y < scenario_.height;
    // Direction: the facing vector mapped into the image, 0 = +x, 90 = up.
    const double h = w.heading_deg() * kDeg;
    const cv::Point2f c = px(w.position());
    const cv::Point2f ahead = px(w.position() + cv::Point2d(std::cos(h), std::sin(h)));
    p.direction_deg = wrap360(std::atan2(-(ahead.y - c.y), ahead.x - c.x) / kDeg);
    // Body: the clothes' rotated rectangle (shoulders with upper arms x chest depth; the
    // shoulder line is the width), OpenCV angle convention.
    const cv::Point2d left(-std::sin(h), std::cos(h));
    const double k = w.spec().look.scale;
    const cv::Point2f sh = px(w.position() + left * (Figure::kBodyHalf * k));
    const cv::Point2f fr = px(w.position() + cv::Point2d(std::cos(h), std::sin(h)) * (Figure::kTorsoHalf * k));
    const float bw = float(2 * cv::norm(sh - c)), bh = float(2 * cv::norm(fr - c));
    p.body = cv::RotatedRect(c, cv::Size2f(bw, bh), float(std::atan2(sh.y - c.y, sh.x - c.x) / kDeg));
    gt.people.push_back(p);
  }
  return gt;
}

DroneState World::drone_state() const {
  std::lock_guard lk(cmd_mu_);
  return navdata_;
}

DroneState World::measure() const {
  const DronePose& d = drone_.pose();
  DroneState s;
  s.flying = d.flying;
  s.altitude_m = d.z;
  s.roll_deg = d.roll_deg;
  s.pitch_deg = d.pitch_deg;
  // AR.Drone reports yaw clockwise from its start heading; ours is world CCW: report -(yaw - start).
  s.yaw_deg = wrap360(-(d.yaw_deg - scenario_.drone_yaw_deg) + 180) - 180;
  const double yaw = d.yaw_deg * kDeg;
  const cv::Point2d v = drone_.measured_velocity();  // over the ground, as the bottom camera sees it
  s.vx_mps = v.dot({std::cos(yaw), std::sin(yaw)});
  s.vy_mps = v.dot({std::sin(yaw), -std::cos(yaw)});
  s.vz_mps = d.vz;
  s.battery_pct = drone_.battery();
  return s;
}

cv::Point2d course_goal(const Scenario& s) {
  if (s.goal) return *s.goal;
  for (const auto& p : s.people)
    if (p.target) {
      Walker w(p);
      double total = p.start_s;
      for (const auto& seg : p.path) total += seg.duration_s + (seg.turn != 0 ? 0.3 : 0);
      for (double t = 0; t < total + 0.1; t += 1.0 / s.fps) w.step(1.0 / s.fps);
      return w.position();
    }
  return {};
}

std::shared_ptr<WorldSlot> world_slot(const std::string& name) {
  static std::mutex mu;
  static std::map<std::string, std::shared_ptr<WorldSlot>> slots;
  std::lock_guard lk(mu);
  auto& s = slots[name];
  if (!s) s = std::make_shared<WorldSlot>();
  return s;
}

}  // namespace skygraph::sim
