// The randomize: block: every appearance factor real top-down footage has, drawn from a
// seed. Each factor draws from its own stream (seed, factor name), so leaving one factor
// out does not change what the others draw: "the same scenes without X" is exact.
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <sstream>

#include "scenario.hpp"

namespace skygraph::sim {

const std::vector<std::string>& randomize_factors() {
  static const std::vector<std::string> f = {"hair", "caps", "skin", "clothes", "sleeves", "pattern", "ground_hue", "bags", "size",
                                             "shadows", "lighting", "white_balance", "exposure", "noise", "compression",
                                             "blur", "camera", "ground"};
  return f;
}

namespace {

std::uint64_t stream(std::uint64_t seed, const std::string& factor) {
  std::uint64_t h = 1469598103934665603ull ^ (seed * 0x9E3779B97F4A7C15ull);
  for (char c : factor) h = (h ^ std::uint8_t(c)) * 1099511628211ull;
  return h ? h : 1;
}

cv::Scalar from_hsv(double h, double s, double v) {
  cv::Mat px(1, 1, CV_8UC3, cv::Scalar(std::clamp(h, 0.0, 179.0), std::clamp(s, 0.0, 255.0), std::clamp(v, 0.0, 255.0)));
  cv::cvtColor(px, px, cv::COLOR_HSV2BGR);
  const cv::Vec3b b = px.at<cv::Vec3b>(0, 0);
  return {double(b[0]), double(b[1]), double(b[2])};
}

double wrap_hue(double h) { return std::fmod(std::fmod(h, 180) + 180, 180); }

// Pick an index by weights.
int pick(cv::RNG& rng, std::initializer_list<double> w) {
  double total = 0;
  for (double x : w) total += x;
  double u = rng.uniform(0.0, total);
  int i = 0;
  for (double x : w) {
    if (u < x) return i;
    u -= x, ++i;
  }
  return i - 1;
}

// The floor's dominant hue per procedural ground (what a shirt "close to the floor" is near).
double ground_hue(Ground g) {
  switch (g) {
    case Ground::simple: return 103;     // blue sheet
    case Ground::cluttered: return 15;   // wooden floor
    case Ground::outdoors: return 60;    // grass beside the pavement
  }
  return 0;
}

// People in the same clothes wear the same garment: draw per clothes colour.
template <class F>
void per_garment(Scenario& s, F&& f) {
  std::vector<cv::Scalar> seen;
  std::vector<Look> looks;
  std::vector<cv::Scalar> colours;
  for (auto& p : s.people) {
    auto it = std::find(seen.begin(), seen.end(), p.clothes);
    if (it == seen.end()) {
      seen.push_back(p.clothes);
      f(p);
      looks.push_back(p.look), colours.push_back(p.clothes);
    } else {
      const size_t k = size_t(it - seen.begin());
      p.look.sleeves = looks[k].sleeves, p.look.pattern = looks[k].pattern;
      p.look.pattern_colour = looks[k].pattern_colour, p.look.pattern_scale_m = looks[k].pattern_scale_m;
      p.clothes = colours[k];
    }
  }
}

}  // namespace

void apply_randomize(Scenario& s) {
  const auto has = [&](const char* f) { return std::find(s.randomize.factors.begin(), s.randomize.factors.end(), f) != s.randomize.factors.end(); };
  auto rng_for = [&](const char* f) { return cv::RNG(stream(s.randomize.seed, f)); };
  if (has("hair")) {
    cv::RNG r = rng_for("hair");
    for (auto& p : s.people) {
      const int k = pick(r, {0.4, 0.25, 0.15, 0.1, 0.1});  // black, brown, blond, grey, bald
      const double v = r.uniform(0.8, 1.2);
      static const cv::Scalar hair[] = {{24, 22, 26}, {30, 52, 85}, {95, 165, 205}, {150, 150, 155}};
      if (k == 4) p.look.bald = true;
      else p.look.hair = hair[k] * v;
    }
  }
  if (has("skin")) {
    cv::RNG r = rng_for("skin");
    for (auto& p : s.people) {
      const double t = r.uniform(0.0, 1.0);  // light to dark
      p.look.skin = cv::Scalar(175, 205, 238) * (1 - t) + cv::Scalar(40, 62, 100) * t;
    }
  }
  if (has("caps")) {
    cv::RNG r = rng_for("caps");
    for (auto& p : s.people)
      if (r.uniform(0.0, 1.0) < 0.2) p.cap = from_hsv(r.uniform(0, 180), r.uniform(0, 255), r.uniform(40, 250));
  }
  if (has("sleeves") || has("pattern") || has("clothes")) {
    cv::RNG rs = rng_for("sleeves"), rp = rng_for("pattern"), rc = rng_for("clothes");
    per_garment(s, [&](PersonSpec& p) {
      if (has("clothes")) p.clothes = from_hsv(rc.uniform(0, 180), rc.uniform(70, 255), rc.uniform(60, 240));
      if (has("sleeves")) p.look.sleeves = Sleeves(pick(rs, {0.4, 0.35, 0.25}));
      if (has("pattern")) {
        p.look.pattern = Pattern(pick(rp, {0.4, 0.25, 0.2, 0.15}));
        p.look.pattern_colour = rp.uniform(0.0, 1.0) < 0.4 ? cv::Scalar::all(rp.uniform(20, 250))
                                                             : from_hsv(rp.uniform(0, 180), rp.uniform(60, 255), rp.uniform(60, 250));
        p.look.pattern_scale_m = rp.uniform(0.03, 0.09);
      }
    });
  }
  if (has("ground_hue")) {
    // A shirt whose hue is close to the floor's: the target's garment (and its look-alikes').
    cv::RNG r = rng_for("ground_hue");
    if (r.uniform(0.0, 1.0) < 0.35) {
      const auto target = std::find_if(s.people.begin(), s.people.end(), [](const PersonSpec& p) { return p.target; });
      if (target != s.people.end()) {
        const cv::Scalar old = target->clothes;
        const double h = wrap_hue(ground_hue(s.ground) + (r.uniform(0, 2) ? 1 : -1) * r.uniform(6.0, 16.0));
        const cv::Scalar c = from_hsv(h, r.uniform(110, 240), r.uniform(110, 230));
        for (auto& p : s.people)
          if (p.clothes == old) p.clothes = c;
      }
    }
  }
  if (has("bags")) {
    cv::RNG r = rng_for("bags");
    for (auto& p : s.people)
      if (r.uniform(0.0, 1.0) < 0.3) {
        p.look.bag = from_hsv(r.uniform(0, 180), r.uniform(0, 200), r.uniform(30, 200));
        p.look.backpack = r.uniform(0.0, 1.0) < 0.7;
      }
  }
  if (has("size")) {
    cv::RNG r = rng_for("size");
    for (auto& p : s.people) {
      p.look.scale = r.uniform(0.72, 1.12);
      p.head_radius_m = 0.1 * (0.6 + 0.4 * p.look.scale) * r.uniform(0.93, 1.07);  // children's heads are large for their bodies
    }
  }
  Imaging& im = s.imaging;
  if (has("shadows")) {
    cv::RNG r = rng_for("shadows");
    if (r.uniform(0.0, 1.0) >= 0.3) {  // else overcast
      im.shadow_strength = r.uniform(0.2, 0.55);
      im.sun_azimuth_deg = r.uniform(0.0, 360.0);
      im.shadow_length = r.uniform(0.15, 0.9);
      im.shadow_softness_m = r.uniform(0.01, 0.15);
    }
  }
  if (has("lighting")) {
    cv::RNG r = rng_for("lighting");
    im.gain = r.uniform(0.7, 1.3);
    im.light_gradient = r.uniform(0.0, 0.3);
  }
  if (has("white_balance")) {
    cv::RNG r = rng_for("white_balance");
    im.white_balance = {r.uniform(0.85, 1.15), 1.0, r.uniform(0.85, 1.15)};
  }
  if (has("exposure")) {
    cv::RNG r = rng_for("exposure");
    im.exposure_step = r.uniform(0.0, 0.2);
    im.exposure_period_s = r.uniform(2.0, 5.0);
  }
  if (has("noise")) {
    cv::RNG r = rng_for("noise");
    s.noise = r.uniform(1.0, 9.0);
  }
  if (has("compression")) {
    cv::RNG r = rng_for("compression");
    if (r.uniform(0.0, 1.0) < 0.6) im.jpeg_quality = r.uniform(25, 91);
  }
  if (has("blur")) {
    cv::RNG r = rng_for("blur");
    if (r.uniform(0.0, 1.0) < 0.4) im.blur_px = r.uniform(1.5, 5.0), im.blur_angle_deg = r.uniform(0.0, 180.0);
  }
  if (has("camera")) {
    cv::RNG r = rng_for("camera");
    switch (pick(r, {0.4, 0.3, 0.15, 0.15})) {
      case 0: s.width = 640, s.height = 480; break;
      case 1: s.width = 640, s.height = 360; break;  // the AR.Drone 2 bottom stream: 4:3 stretched into 640x360
      case 2: s.width = 320, s.height = 240; break;
      default: s.width = 1280, s.height = 720, im.square_pixels = true; break;
    }
  }
  if (has("ground") && s.ground_photo.empty()) {
    cv::RNG r = rng_for("ground");
    im.ground_hue_shift = r.uniform(-25.0, 25.0);
    im.ground_saturation = r.uniform(0.6, 1.3);
  }
}

std::string describe_draws(const Scenario& s) {
  std::ostringstream os;
  auto bgr = [](const cv::Scalar& c) {
    std::ostringstream o;
    o << "[" << int(c[0]) << ", " << int(c[1]) << ", " << int(c[2]) << "]";
    return o.str();
  };
  static const char* sleeves[] = {"long", "short", "bare"};
  static const char* patterns[] = {"plain", "stripes", "checks", "print"};
  const Imaging& im = s.imaging;
  os << "# what randomize: drew (seed " << s.randomize.seed << ")\nscenario: " << s.name << "\nfactors: [";
  for (size_t i = 0; i < s.randomize.factors.size(); ++i) os << (i ? ", " : "") << s.randomize.factors[i];
  os << "]\ncamera: " << s.width << "x" << s.height << (im.square_pixels ? " square pixels" : "") << "\nnoise: " << s.noise
     << "\nshadows: { strength: " << im.shadow_strength << ", azimuth: " << im.sun_azimuth_deg << ", length: " << im.shadow_length
     << ", softness: " << im.shadow_softness_m << " }\nlight: { gain: " << im.gain << ", gradient: " << im.light_gradient
     << ", white_balance: [" << im.white_balance[0] << ", 1, " << im.white_balance[2] << "], exposure_step: " << im.exposure_step
     << " }\njpeg_quality: " << im.jpeg_quality << "\nblur_px: " << im.blur_px << "\nground_tint: { hue: " << im.ground_hue_shift
     << ", saturation: " << im.ground_saturation << " }\npeople:\n";
  for (const auto& p : s.people) {
    const Look& l = p.look;
    os << "  - { id: " << p.id << (p.target ? ", target: true" : "") << ", clothes: " << bgr(p.clothes)
       << ", hair: " << (p.cap ? "cap " + bgr(*p.cap) : l.bald ? std::string("bald") : bgr(l.hair)) << ", skin: " << bgr(l.skin)
       << ", sleeves: " << sleeves[int(l.sleeves)] << ", pattern: " << patterns[int(l.pattern)]
       << (l.pattern != Pattern::plain ? " " + bgr(l.pattern_colour) : std::string()) << ", bag: "
       << (l.bag ? (l.backpack ? "backpack " : "shoulder bag ") + bgr(*l.bag) : std::string("none")) << ", size: " << l.scale
       << ", head_radius: " << p.head_radius_m << " }\n";
  }
  return os.str();
}

}  // namespace skygraph::sim
