#include "scenario.hpp"

#include <opencv2/imgcodecs.hpp>

#include <yaml-cpp/yaml.h>

#include <skygraph/detail/yaml_params.hpp>
#include <skygraph/node.hpp>

#include <fstream>
#include <sstream>

namespace skygraph::sim {

namespace {

// Far beyond any experiment, low enough that a typo (people: 1e6 copies) is an error, not an hour.
constexpr std::size_t kMaxPeople = 500, kMaxSegments = 10000;

struct Reader {
  std::string file;
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& msg) const {
    auto m = n.Mark();
    throw Error(file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) + ": " + key + ": " + msg);
  }
  void only(const YAML::Node& map, const std::vector<std::string>& keys, const std::string& what) const {
    if (!map.IsMap()) fail(map, what, "must be a map");
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) fail(kv.first, what, "keys must be plain names");
      const auto k = kv.first.Scalar();
      if (std::find(keys.begin(), keys.end(), k) == keys.end())
        fail(kv.first, what, "unknown key '" + k + "'" + detail::did_you_mean(k, keys));
    }
  }
  double num(const YAML::Node& n, const std::string& key, double lo, double hi) const {
    double v;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, key, "expects a number");
    }
    if (!(v >= lo && v <= hi)) {
      std::ostringstream os;
      os << "must be in [" << lo << ", " << hi << "], got " << v;
      fail(n, key, os.str());
    }
    return v;
  }
  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(n, key, "expects a single value");
    return n.Scalar();
  }
  bool flag(const YAML::Node& n, const std::string& key) const {
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) fail(n, key, "expects true or false");
    return v;
  }
  cv::Point2d point(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence() || n.size() != 2) fail(n, key, "expects [x, y] in metres");
    return {num(n[0], key, -1e4, 1e4), num(n[1], key, -1e4, 1e4)};
  }
  cv::Scalar colour(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence() || n.size() != 3) fail(n, key, "expects [b, g, r] in 0..255");
    return {num(n[0], key, 0, 255), num(n[1], key, 0, 255), num(n[2], key, 0, 255)};
  }
};

PersonSpec person(const Reader& r, const YAML::Node& n, int index) {
  const std::string where = "people[" + std::to_string(index) + "]";
  r.only(n, {"id", "target", "start", "heading", "clothes", "cap", "head_radius", "enter_at", "path"}, where);
  PersonSpec p;
  p.id = n["id"] ? int(r.num(n["id"], where + ".id", 0, 1e6)) : index + 1;
  if (n["target"]) p.target = r.flag(n["target"], where + ".target");
  if (!n["start"]) r.fail(n, where, "needs start: [x, y]");
  p.start = r.point(n["start"], where + ".start");
  if (n["heading"]) p.heading_deg = r.num(n["heading"], where + ".heading", -720, 720);
  if (n["clothes"]) p.clothes = r.colour(n["clothes"], where + ".clothes");
  if (n["cap"]) p.cap = r.colour(n["cap"], where + ".cap");
  if (n["head_radius"]) p.head_radius_m = r.num(n["head_radius"], where + ".head_radius", 0.05, 0.2);
  if (n["enter_at"]) p.start_s = r.num(n["enter_at"], where + ".enter_at", 0, 1e5);
  if (n["path"]) {
    if (!n["path"].IsSequence()) r.fail(n["path"], where + ".path", "must be a list of segments");
    if (n["path"].size() > kMaxSegments) r.fail(n["path"], where + ".path", "at most " + std::to_string(kMaxSegments) + " segments");
    int i = 0;
    for (const auto& s : n["path"]) {
      const std::string sw = where + ".path[" + std::to_string(i++) + "]";
      r.only(s, {"for", "speed", "turn_rate", "turn", "zigzag", "period"}, sw);
      PathSegment seg;
      if (s["for"]) seg.duration_s = r.num(s["for"], sw + ".for", 0, 1e5);
      if (s["speed"]) seg.speed = r.num(s["speed"], sw + ".speed", 0, 4);
      if (s["turn_rate"]) seg.turn_rate = r.num(s["turn_rate"], sw + ".turn_rate", -360, 360);
      if (s["turn"]) seg.turn = r.num(s["turn"], sw + ".turn", -360, 360);
      if (s["zigzag"]) seg.zigzag = r.num(s["zigzag"], sw + ".zigzag", 0, 80);
      if (s["period"]) seg.period = r.num(s["period"], sw + ".period", 0.2, 60);
      if (!s["for"] && !s["turn"]) r.fail(s, sw, "needs for: seconds (or turn: degrees)");
      p.path.push_back(seg);
    }
  }
  return p;
}

DroneProfile read_profile(const Reader& r, const YAML::Node& n, const std::string& where) {
  DroneProfile p;
  if (n["profile"]) {
    const std::string base = r.text(n["profile"], where + ".profile");
    try {
      p = named_profile(base);
    } catch (const Error& e) {
      r.fail(n["profile"], where + ".profile", e.what());
    }
  }
  auto num = [&](const char* key, double& v, double lo, double hi) {
    if (n[key]) v = r.num(n[key], where + "." + key, lo, hi);
  };
  if (n["speed"]) {
    const auto m = r.text(n["speed"], where + ".speed");
    if (m == "curve") p.speed = DroneProfile::Speed::curve;
    else if (m == "tilt") p.speed = DroneProfile::Speed::tilt;
    else r.fail(n["speed"], where + ".speed", "must be curve or tilt, got '" + m + "'");
  }
  num("max_speed", p.max_speed, 0.5, 20);
  num("speed_per_deg", p.speed_per_deg, 0.05, 1);
  num("min_lateral", p.min_lateral, 0, 5);
  num("min_forward", p.min_forward, 0, 5);
  num("min_vertical", p.min_vertical, 0, 2);
  num("min_yaw", p.min_yaw, 0, 90);
  num("dead_zone", p.dead_zone, 0, 0.3);
  num("euler_angle_max", p.euler_angle_max_deg, 5, 30);
  num("tau", p.tau, 0.02, 5);
  num("tau_tilt", p.tau_tilt, 0.01, 2);
  num("tau_z", p.tau_z, 0.01, 5);
  num("tau_yaw", p.tau_yaw, 0.01, 5);
  num("max_vz", p.max_vz, 0.1, 3);
  num("max_yaw_rate", p.max_yaw_rate, 10, 720);
  if (n["firmware_hover"]) p.firmware_hover = r.flag(n["firmware_hover"], where + ".firmware_hover");
  num("hover_gain", p.hover_gain, 0, 10);
  num("wind_coupling", p.wind_coupling, 0, 1);
  num("takeoff_climb", p.takeoff_climb, 0.1, 1);
  num("flight_minutes", p.flight_minutes, 1, 600);
  num("picture_hz", p.picture_hz, 1, 120);
  num("picture_jitter", p.picture_jitter, 0, 1);
  num("repeat", p.repeat, 0, 0.9);
  num("drop", p.drop, 0, 0.9);
  num("navdata_hz", p.navdata_hz, 1, 1000);
  num("latency", p.latency_s, 0, 2);
  num("velocity_noise", p.velocity_noise, 0, 2);
  // A named profile with overrides is no longer that profile: say so in its name.
  for (const auto& kv : n)
    if (kv.first.Scalar() != "profile" && std::find(profile_keys().begin(), profile_keys().end(), kv.first.Scalar()) != profile_keys().end()) {
      p.name += "+";
      break;
    }
  return p;
}

}  // namespace

const std::vector<std::string>& profile_keys() {
  static const std::vector<std::string> k{"profile", "speed", "max_speed", "speed_per_deg", "min_lateral", "min_forward",
                                          "min_vertical", "min_yaw", "dead_zone", "euler_angle_max", "tau", "tau_tilt",
                                          "tau_z", "tau_yaw", "max_vz", "max_yaw_rate", "firmware_hover", "hover_gain",
                                          "wind_coupling", "takeoff_climb", "flight_minutes", "picture_hz", "picture_jitter", "repeat",
                                          "drop", "navdata_hz", "latency", "velocity_noise"};
  return k;
}

bool names_profile_file(const std::string& spec) {
  return spec.find('/') != std::string::npos || spec.ends_with(".yaml") || spec.ends_with(".yml");
}

DroneProfile load_profile(const std::string& spec) {
  std::error_code ec;
  if (!names_profile_file(spec)) return named_profile(spec);
  if (!std::filesystem::is_regular_file(spec, ec)) throw Error("cannot open drone profile file '" + spec + "'");
  std::ifstream in(spec);
  std::stringstream ss;
  ss << in.rdbuf();
  Reader r{spec};
  YAML::Node root;
  try {
    root = YAML::Load(ss.str());
  } catch (const YAML::ParserException& e) {
    throw Error(spec + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                ": malformed YAML: " + e.msg);
  }
  if (!root.IsMap()) throw Error(spec + ":1:1: a drone profile must be a YAML map (profile: NAME, key: value)");
  r.only(root, profile_keys(), "profile");
  DroneProfile p = read_profile(r, root, "profile");
  p.name = std::filesystem::path(spec).stem().string();
  return p;
}

std::string to_string(Ground g) {
  switch (g) {
    case Ground::simple: return "simple";
    case Ground::cluttered: return "cluttered";
    case Ground::outdoors: return "outdoors";
  }
  return "?";
}

Scenario parse_scenario(const std::string& text, const std::string& name) {
  Reader r{name};
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw Error(name + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                ": malformed YAML: " + e.msg);
  }
  if (!root.IsMap()) throw Error(name + ":1:1: a scenario must be a YAML map");
  r.only(root, {"scenario", "description", "seed", "ground", "ground_photo", "altitude", "frames", "fps", "camera", "wind",
                "exposure_drift", "noise", "drone", "goal", "people", "randomize"},
         "scenario");
  Scenario s;
  s.name = root["scenario"] ? r.text(root["scenario"], "scenario") : std::filesystem::path(name).stem().string();
  if (root["seed"]) s.seed = std::uint64_t(r.num(root["seed"], "seed", 0, 4e9));
  if (root["ground"]) {
    const auto g = r.text(root["ground"], "ground");
    if (g == "simple") s.ground = Ground::simple;
    else if (g == "cluttered") s.ground = Ground::cluttered;
    else if (g == "outdoors") s.ground = Ground::outdoors;
    else r.fail(root["ground"], "ground", "must be simple, cluttered or outdoors, got '" + g + "'" +
                                              detail::did_you_mean(g, {"simple", "cluttered", "outdoors"}));
  }
  if (auto g = root["ground_photo"]) {
    r.only(g, {"file", "width"}, "ground_photo");
    if (!g["file"]) r.fail(g, "ground_photo", "needs file: an image to lay on the floor");
    std::filesystem::path f = r.text(g["file"], "ground_photo.file");
    if (f.is_relative()) f = std::filesystem::path(name).parent_path() / f;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(f, ec)) r.fail(g["file"], "ground_photo.file", "'" + f.string() + "' is not a file");
    s.ground_photo = cv::imread(f.string(), cv::IMREAD_COLOR);
    if (s.ground_photo.empty()) r.fail(g["file"], "ground_photo.file", "'" + f.string() + "' is not an image OpenCV reads");
    if (g["width"]) s.ground_photo_width_m = r.num(g["width"], "ground_photo.width", 1, 10000);
  }
  if (root["altitude"]) s.altitude_m = r.num(root["altitude"], "altitude", 0.5, 20);
  if (root["frames"]) s.frames = int(r.num(root["frames"], "frames", 1, 1e7));
  if (root["fps"]) s.fps = r.num(root["fps"], "fps", 1, 240);
  if (auto c = root["camera"]) {
    r.only(c, {"width", "height", "square_pixels"}, "camera");
    if (c["width"]) s.width = int(r.num(c["width"], "camera.width", 32, 4096));
    if (c["height"]) s.height = int(r.num(c["height"], "camera.height", 32, 4096));
    // Else the study's view is stretched to the size (a 16:9 size: the AR.Drone 2's stream).
    if (c["square_pixels"]) s.imaging.square_pixels = r.flag(c["square_pixels"], "camera.square_pixels");
  }
  if (auto w = root["wind"]) {
    r.only(w, {"mean", "gust", "shake"}, "wind");
    if (w["mean"]) s.wind.mean = r.point(w["mean"], "wind.mean");
    if (w["gust"]) s.wind.gust = r.num(w["gust"], "wind.gust", 0, 10);
    if (w["shake"]) s.wind.shake = r.num(w["shake"], "wind.shake", 0, 10);
  }
  if (root["exposure_drift"]) s.exposure_drift = r.num(root["exposure_drift"], "exposure_drift", 0, 0.5);
  if (root["noise"]) s.noise = r.num(root["noise"], "noise", 0, 40);
  if (auto d = root["drone"]) {
    std::vector<std::string> keys{"start", "yaw", "altitude"};
    keys.insert(keys.end(), profile_keys().begin(), profile_keys().end());
    r.only(d, keys, "drone");
    s.profile = read_profile(r, d, "drone");
    if (d["altitude"]) s.drone_altitude_m = r.num(d["altitude"], "drone.altitude", 0, 20);
    if (d["start"]) s.drone_start = r.point(d["start"], "drone.start");
    if (d["yaw"]) s.drone_yaw_deg = r.num(d["yaw"], "drone.yaw", -720, 720);
  }
  if (root["goal"]) s.goal = r.point(root["goal"], "goal");
  if (!root["people"] || !root["people"].IsSequence()) r.fail(root, "people", "needs a list of people");
  if (root["people"].size() > kMaxPeople) r.fail(root["people"], "people", "at most " + std::to_string(kMaxPeople) + " people");
  int i = 0, targets = 0;
  for (const auto& p : root["people"]) {
    s.people.push_back(person(r, p, i++));
    targets += s.people.back().target;
  }
  if (targets > 1) r.fail(root["people"], "people", "at most one person can be target: true");
  if (targets == 0 && !s.people.empty()) s.people.front().target = true;
  if (auto z = root["randomize"]) {
    r.only(z, {"seed", "factors", "except"}, "randomize");
    s.randomize.on = true;
    s.randomize.seed = z["seed"] ? std::uint64_t(r.num(z["seed"], "randomize.seed", 0, 4e9)) : s.seed;
    auto names = [&](const YAML::Node& n, const std::string& key) {
      std::vector<std::string> v;
      if (!n.IsSequence()) r.fail(n, key, "expects a list of factor names");
      for (const auto& f : n) {
        const std::string name = r.text(f, key);
        const auto& all = randomize_factors();
        if (std::find(all.begin(), all.end(), name) == all.end())
          r.fail(f, key, "unknown factor '" + name + "'" + detail::did_you_mean(name, all));
        v.push_back(name);
      }
      return v;
    };
    s.randomize.factors = z["factors"] ? names(z["factors"], "randomize.factors") : randomize_factors();
    if (z["except"]) {
      const auto out = names(z["except"], "randomize.except");
      std::erase_if(s.randomize.factors, [&](const std::string& f) { return std::find(out.begin(), out.end(), f) != out.end(); });
    }
    apply_randomize(s);
  }
  return s;
}

Scenario load_scenario(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::exists(file, ec) && !std::filesystem::is_regular_file(file, ec))
    throw Error("scenario '" + file.string() + "' is not a regular file");
  std::ifstream in(file);
  if (!in) throw Error("cannot open scenario file '" + file.string() + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  Scenario s = parse_scenario(ss.str(), file.string());
  s.file = file;
  return s;
}

}  // namespace skygraph::sim
