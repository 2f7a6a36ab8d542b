#include "ground.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>

namespace skygraph::sim {

std::uint64_t hash64(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d) {
  auto mix = [](std::uint64_t x) {  // splitmix64 finaliser
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
  };
  return mix(mix(mix(mix(a) ^ b) ^ c) ^ d);
}

double hash01(std::uint64_t h) { return double(h >> 11) * (1.0 / 9007199254740992.0); }

namespace {

constexpr double S = GroundTexture::kPxPerM;
constexpr int kChunkPx = int(GroundTexture::kChunkM * GroundTexture::kPxPerM);
constexpr int kShift = 3;  // sub-pixel drawing
constexpr double kSub = 1 << kShift;

std::uint64_t u(int v) { return std::uint64_t(std::int64_t(v)); }

// World metres → fixed-point chunk pixels.
struct ChunkFrame {
  double x0, y0;
  cv::Point px(double x, double y) const { return {cvRound((x - x0) * S * kSub), cvRound((y - y0) * S * kSub)}; }
  int len(double m) const { return std::max(1, cvRound(m * S * kSub)); }
  int thick(double m) const { return std::max(1, cvRound(m * S)); }
};

constexpr int kLowPx = kChunkPx / 4;  // noise fields are smooth: compute them at 1/4 resolution

// Smooth value noise in [-1, 1] on a world lattice of `cell` metres, at 1/4 resolution.
// Lattice points sit on chunk corners, so neighbouring chunks agree at their border.
cv::Mat noise_field(std::uint64_t seed, int cx, int cy, double cell) {
  const int n = std::max(1, int(std::round(GroundTexture::kChunkM / cell)));
  std::vector<float> grid(size_t((n + 1) * (n + 1)));
  const int gx0 = cx * n, gy0 = cy * n;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) grid[size_t(j * (n + 1) + i)] = float(hash01(hash64(seed, u(gx0 + i), u(gy0 + j), 77)) * 2 - 1);
  cv::Mat field(kLowPx, kLowPx, CV_32F);
  const double step = double(n) / kLowPx;
  for (int y = 0; y < kLowPx; ++y) {
    const double gy = (y + 0.5) * step;
    const int j = std::min(int(gy), n - 1);
    const double fy = gy - j, sy = fy * fy * (3 - 2 * fy);
    const float* r0 = &grid[size_t(j * (n + 1))];
    const float* r1 = r0 + (n + 1);
    float* out = field.ptr<float>(y);
    for (int x = 0; x < kLowPx; ++x) {
      const double gx = (x + 0.5) * step;
      const int i = std::min(int(gx), n - 1);
      const double fx = gx - i, sx = fx * fx * (3 - 2 * fx);
      out[x] = float((r0[i] * (1 - sx) + r0[i + 1] * sx) * (1 - sy) + (r1[i] * (1 - sx) + r1[i + 1] * sx) * sy);
    }
  }
  return field;
}

// tex += amp * tint * field, upsampled in 16 bits (no full-size float buffers).
void add_noise(cv::Mat& tex, const cv::Mat& field, double amp, cv::Scalar tint) {
  cv::Mat chans[3] = {field * (amp * tint[0]), field * (amp * tint[1]), field * (amp * tint[2])};
  cv::Mat small, small16;
  cv::merge(chans, 3, small);
  small.convertTo(small16, CV_16SC3);
  thread_local cv::Mat big;
  cv::resize(small16, big, tex.size(), 0, 0, cv::INTER_LINEAR);
  cv::add(tex, big, tex, cv::noArray(), CV_8UC3);
}

void add_value_noise(cv::Mat& tex, std::uint64_t seed, int cx, int cy, double cell, double amp, cv::Scalar tint) {
  add_noise(tex, noise_field(seed, cx, cy, cell), amp, tint);
}

// Calls f(cell_x, cell_y, hash) for the cells around a chunk whose features may reach into it.
template <class F>
void each_cell(int cx, int cy, std::uint64_t seed, std::uint64_t salt, F f) {
  for (int j = cy - 1; j <= cy + 1; ++j)
    for (int i = cx - 1; i <= cx + 1; ++i) f(i, j, hash64(seed, u(i), u(j), salt));
}

double rnd(std::uint64_t& h) {
  h = hash64(h);
  return hash01(h);
}

}  // namespace

GroundTexture::GroundTexture(Ground kind, std::uint64_t seed) : kind_(kind), seed_(seed) {}

GroundTexture::GroundTexture(cv::Mat photo, double width_m)
    : kind_(Ground::outdoors), seed_(0), photo_(std::move(photo)), photo_px_per_m_(photo_.cols / width_m) {}

const cv::Mat& GroundTexture::chunk(int cx, int cy) {
  const auto key = std::make_pair(cx, cy);
  auto it = index_.find(key);
  if (it != index_.end()) {
    lru_.splice(lru_.begin(), lru_, it->second);
    return it->second->second;
  }
  cv::Mat tex(kChunkPx, kChunkPx, CV_8UC3);
  paint(tex, cx, cy);
  if (tint_hue_ != 0 || tint_sat_ != 1) {  // another floor of the same kind: other paint, other wood
    cv::Mat hsv;
    cv::cvtColor(tex, hsv, cv::COLOR_BGR2HSV);
    std::vector<cv::Mat> ch;
    cv::split(hsv, ch);
    cv::Mat h16;
    ch[0].convertTo(h16, CV_16S, 1, tint_hue_ + 180);
    h16.forEach<short>([](short& v, const int*) { v = short(v % 180); });
    h16.convertTo(ch[0], CV_8U);
    ch[1].convertTo(ch[1], CV_8U, tint_sat_);
    cv::merge(ch, hsv);
    cv::cvtColor(hsv, tex, cv::COLOR_HSV2BGR);
  }
  lru_.emplace_front(key, tex);
  index_[key] = lru_.begin();
  if (lru_.size() > 32) {  // ~60 MB: enough for the view at 10 m altitude
    index_.erase(lru_.back().first);
    lru_.pop_back();
  }
  return lru_.front().second;
}

void GroundTexture::render(cv::Mat& img, const cv::Matx23d& A) {
  // World bounding box of the image.
  cv::Matx23d inv;
  cv::invertAffineTransform(A, inv);
  double xmin = 1e18, xmax = -1e18, ymin = 1e18, ymax = -1e18;
  for (auto [u, v] : {std::pair{0.0, 0.0}, {double(img.cols), 0.0}, {0.0, double(img.rows)}, {double(img.cols), double(img.rows)}}) {
    const double x = inv(0, 0) * u + inv(0, 1) * v + inv(0, 2), y = inv(1, 0) * u + inv(1, 1) * v + inv(1, 2);
    xmin = std::min(xmin, x), xmax = std::max(xmax, x), ymin = std::min(ymin, y), ymax = std::max(ymax, y);
  }
  // Canvas: texture pixels covering that box (plus a 2 px margin for interpolation).
  const int px0 = int(std::floor(xmin * S)) - 2, py0 = int(std::floor(ymin * S)) - 2;
  const int px1 = int(std::ceil(xmax * S)) + 2, py1 = int(std::ceil(ymax * S)) + 2;
  canvas_.create(py1 - py0, px1 - px0, CV_8UC3);
  const int cx0 = int(std::floor(double(px0) / kChunkPx)), cx1 = int(std::floor(double(px1 - 1) / kChunkPx));
  const int cy0 = int(std::floor(double(py0) / kChunkPx)), cy1 = int(std::floor(double(py1 - 1) / kChunkPx));
  for (int cy = cy0; cy <= cy1; ++cy)
    for (int cx = cx0; cx <= cx1; ++cx) {
      const cv::Mat& tex = chunk(cx, cy);
      const cv::Rect chunk_rect(cx * kChunkPx, cy * kChunkPx, kChunkPx, kChunkPx);
      const cv::Rect want = chunk_rect & cv::Rect(px0, py0, px1 - px0, py1 - py0);
      if (want.empty()) continue;
      tex(want - chunk_rect.tl()).copyTo(canvas_(want - cv::Point(px0, py0)));
    }
  // image ← world ← canvas
  const cv::Matx33d W(1 / S, 0, px0 / S, 0, 1 / S, py0 / S, 0, 0, 1);
  const cv::Matx33d A3(A(0, 0), A(0, 1), A(0, 2), A(1, 0), A(1, 1), A(1, 2), 0, 0, 1);
  const cv::Matx33d M = A3 * W;
  cv::warpAffine(canvas_, img, cv::Matx23d(M(0, 0), M(0, 1), M(0, 2), M(1, 0), M(1, 1), M(1, 2)), img.size(),
                 cv::INTER_LINEAR, cv::BORDER_REPLICATE);
}

void GroundTexture::paint(cv::Mat& tex, int cx, int cy) const {
  if (!photo_.empty()) return paint_photo(tex, cx, cy);
  switch (kind_) {
    case Ground::simple: return paint_simple(tex, cx, cy);
    case Ground::cluttered: return paint_cluttered(tex, cx, cy);
    case Ground::outdoors: return paint_outdoors(tex, cx, cy);
  }
}

// The photo, centred on the world's origin and mirrored at its edges (so tiles meet without
// seams), resampled to texture pixels.
void GroundTexture::paint_photo(cv::Mat& tex, int cx, int cy) const {
  auto mirror = [](double v, int n) {
    const double period = 2.0 * n;
    double m = std::fmod(v, period);
    if (m < 0) m += period;
    return float(m < n ? m : period - m - 1);
  };
  cv::Mat mx(1, kChunkPx, CV_32F), my(kChunkPx, 1, CV_32F);
  for (int i = 0; i < kChunkPx; ++i) {
    mx.at<float>(0, i) = mirror((cx * kChunkPx + i) / S * photo_px_per_m_ + photo_.cols / 2.0, photo_.cols);
    my.at<float>(i, 0) = mirror((cy * kChunkPx + i) / S * photo_px_per_m_ + photo_.rows / 2.0, photo_.rows);
  }
  cv::Mat map_x, map_y;
  cv::repeat(mx, kChunkPx, 1, map_x);
  cv::repeat(my, 1, kChunkPx, map_y);
  cv::remap(photo_, tex, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REFLECT_101);
}

// A blue plastic sheet: nearly uniform, soft large-scale shading and a few folds.
void GroundTexture::paint_simple(cv::Mat& tex, int cx, int cy) const {
  tex.setTo(cv::Scalar(178, 118, 52));
  add_value_noise(tex, seed_, cx, cy, 1.0, 7, {1, 0.8, 0.5});
  const ChunkFrame cf{cx * kChunkM, cy * kChunkM};
  each_cell(cx, cy, seed_, 1, [&](int i, int j, std::uint64_t h) {
    for (int k = 0; k < 2; ++k) {  // folds: long faint darker lines
      const double x = (i + rnd(h)) * kChunkM, y = (j + rnd(h)) * kChunkM, a = rnd(h) * CV_PI, l = 0.5 + 1.5 * rnd(h);
      cv::line(tex, cf.px(x - l * std::cos(a), y - l * std::sin(a)), cf.px(x + l * std::cos(a), y + l * std::sin(a)),
               cv::Scalar(158, 102, 44), cf.thick(0.02), cv::LINE_AA, kShift);
    }
  });
}

// A gym floor: wood planks, court lines and circles, mats, balls and dark round things.
void GroundTexture::paint_cluttered(cv::Mat& tex, int cx, int cy) const {
  const ChunkFrame cf{cx * kChunkM, cy * kChunkM};
  // Planks 0.1 m wide along x, 2 m long, staggered by row; colour hashed per plank.
  const double pw = 0.1, pl = 2.0;
  const int row0 = int(std::floor(cf.y0 / pw)), row1 = int(std::floor((cf.y0 + kChunkM) / pw));
  for (int r = row0; r <= row1; ++r) {
    const double off = hash01(hash64(seed_, u(r), 11)) * pl;
    const int k0 = int(std::floor((cf.x0 - off) / pl)) - 1, k1 = int(std::floor((cf.x0 + kChunkM - off) / pl)) + 1;
    for (int k = k0; k <= k1; ++k) {
      const double shade = hash01(hash64(seed_, u(r), u(k), 12)) * 30 - 15;
      const double x = off + k * pl, y = r * pw;
      cv::rectangle(tex, cf.px(x, y), cf.px(x + pl, y + pw), cv::Scalar(88 + shade, 142 + shade, 196 + shade * 1.1),
                    cv::FILLED, cv::LINE_8, kShift);
      cv::line(tex, cf.px(x, y), cf.px(x + pl, y), cv::Scalar(60, 100, 140), 1, cv::LINE_8, kShift);
      cv::line(tex, cf.px(x, y), cf.px(x, y + pw), cv::Scalar(60, 100, 140), 1, cv::LINE_8, kShift);
    }
  }
  add_value_noise(tex, seed_, cx, cy, 0.25, 10, {0.6, 0.8, 1.0});
  // Court lines: a 14 m grid of straight lines, centre circles, small circles.
  const double court = 14;
  const int l0 = int(std::floor(cf.x0 / court)), l1 = int(std::floor((cf.x0 + kChunkM) / court)) + 1;
  const int m0 = int(std::floor(cf.y0 / court)), m1 = int(std::floor((cf.y0 + kChunkM) / court)) + 1;
  const cv::Scalar white(235, 240, 240), yellow(40, 200, 230), red(50, 50, 200);
  for (int i = l0 - 1; i <= l1; ++i)
    for (int j = m0 - 1; j <= m1; ++j) {
      const double X = i * court, Y = j * court;
      cv::line(tex, cf.px(X, Y), cf.px(X + court, Y), white, cf.thick(0.05), cv::LINE_AA, kShift);
      cv::line(tex, cf.px(X, Y), cf.px(X, Y + court), white, cf.thick(0.05), cv::LINE_AA, kShift);
      cv::circle(tex, cf.px(X + court / 2, Y + court / 2), cf.len(1.8), yellow, cf.thick(0.05), cv::LINE_AA, kShift);
      cv::line(tex, cf.px(X + court / 2, Y), cf.px(X + court / 2, Y + court), red, cf.thick(0.05), cv::LINE_AA, kShift);
      cv::circle(tex, cf.px(X + 3, Y + court / 2), cf.len(0.9), red, cf.thick(0.04), cv::LINE_AA, kShift);
    }
  // Per 4 m cell: maybe a mat in a clothes-like colour, a few balls, dark round objects.
  const cv::Scalar mats[] = {{60, 60, 190}, {170, 90, 40}, {70, 150, 60}, {40, 160, 200}};
  each_cell(cx, cy, seed_, 2, [&](int i, int j, std::uint64_t h) {
    if (rnd(h) < 0.35) {
      const double x = (i + 0.2 + 0.4 * rnd(h)) * kChunkM, y = (j + 0.2 + 0.4 * rnd(h)) * kChunkM;
      const double a = rnd(h) * 180;
      const cv::RotatedRect rr(cv::Point2f(float(x), float(y)), cv::Size2f(2.0f, 1.0f), float(a));
      cv::Point2f pts[4];
      rr.points(pts);
      std::vector<cv::Point> poly;
      for (auto& p : pts) poly.push_back(cf.px(p.x, p.y));
      cv::fillConvexPoly(tex, poly, mats[int(rnd(h) * 4) % 4], cv::LINE_AA, kShift);
    }
    const int balls = int(rnd(h) * 4);
    for (int b = 0; b < balls; ++b) {
      const double x = (i + rnd(h)) * kChunkM, y = (j + rnd(h)) * kChunkM, r = 0.08 + 0.05 * rnd(h);
      const double kind = rnd(h);
      const cv::Scalar col = kind < 0.4 ? cv::Scalar(30, 30, 35) : kind < 0.7 ? cv::Scalar(30, 90, 200) : cv::Scalar(220, 220, 220);
      cv::circle(tex, cf.px(x, y), cf.len(r), col, cv::FILLED, cv::LINE_AA, kShift);
      cv::ellipse(tex, cf.px(x, y), cv::Size(cf.len(r), cf.len(r * 0.2)), rnd(h) * 180, 0, 360, cv::Scalar(15, 15, 15),
                  cf.thick(0.008), cv::LINE_AA, kShift);
    }
  });
}

// Pavement tiles, grass, stains, manhole covers and tree shadows.
void GroundTexture::paint_outdoors(cv::Mat& tex, int cx, int cy) const {
  const ChunkFrame cf{cx * kChunkM, cy * kChunkM};
  const double tile = 0.4;
  const int i0 = int(std::floor(cf.x0 / tile)), i1 = int(std::floor((cf.x0 + kChunkM) / tile));
  const int j0 = int(std::floor(cf.y0 / tile)), j1 = int(std::floor((cf.y0 + kChunkM) / tile));
  tex.setTo(cv::Scalar(95, 100, 105));  // joints
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const double g = 150 + hash01(hash64(seed_, u(i), u(j), 21)) * 30 - 15;
      cv::rectangle(tex, cf.px(i * tile + 0.008, j * tile + 0.008), cf.px((i + 1) * tile - 0.008, (j + 1) * tile - 0.008),
                    cv::Scalar(g, g + 2, g + 6), cv::FILLED, cv::LINE_8, kShift);
    }
  add_value_noise(tex, seed_, cx, cy, 0.2, 12, {1, 1, 1});
  // Grass where a coarse noise field is high: green patches with soft ragged edges.
  {
    cv::Mat f = noise_field(seed_ ^ 0x55, cx, cy, 2.0) + noise_field(seed_ ^ 0x56, cx, cy, 0.5) * 0.15;
    cv::Mat m8, mask;
    cv::threshold(f, f, 0.45, 255, cv::THRESH_BINARY);
    f.convertTo(m8, CV_8U);
    if (cv::countNonZero(m8) > 0) {
      cv::resize(m8, mask, tex.size(), 0, 0, cv::INTER_LINEAR);
      cv::threshold(mask, mask, 127, 255, cv::THRESH_BINARY);
      cv::Mat green(kChunkPx, kChunkPx, CV_8UC3, cv::Scalar(55, 130, 75));
      add_value_noise(green, seed_ ^ 0x77, cx, cy, 0.1, 25, {0.6, 1, 0.6});
      green.copyTo(tex, mask);
    }
  }
  each_cell(cx, cy, seed_, 3, [&](int i, int j, std::uint64_t h) {
    const int stains = int(rnd(h) * 5);
    for (int s = 0; s < stains; ++s) {
      const double x = (i + rnd(h)) * kChunkM, y = (j + rnd(h)) * kChunkM;
      cv::ellipse(tex, cf.px(x, y), cv::Size(cf.len(0.05 + 0.2 * rnd(h)), cf.len(0.05 + 0.15 * rnd(h))), rnd(h) * 180, 0,
                  360, cv::Scalar(70, 75, 80), cv::FILLED, cv::LINE_AA, kShift);
    }
    if (rnd(h) < 0.5) {  // manhole cover: dark disc with a rim, a Hough false positive
      const double x = (i + rnd(h)) * kChunkM, y = (j + rnd(h)) * kChunkM;
      cv::circle(tex, cf.px(x, y), cf.len(0.3), cv::Scalar(45, 48, 50), cv::FILLED, cv::LINE_AA, kShift);
      cv::circle(tex, cf.px(x, y), cf.len(0.3), cv::Scalar(120, 120, 120), cf.thick(0.02), cv::LINE_AA, kShift);
    }
    if (rnd(h) < 0.4) {  // dark round litter/pebbles around head size
      const double x = (i + rnd(h)) * kChunkM, y = (j + rnd(h)) * kChunkM;
      cv::circle(tex, cf.px(x, y), cf.len(0.06 + 0.06 * rnd(h)), cv::Scalar(35, 35, 40), cv::FILLED, cv::LINE_AA, kShift);
    }
  });
  // Tree shadows: large soft darkening discs, drawn and blurred at 1/4 resolution.
  cv::Mat shade(kLowPx, kLowPx, CV_8UC1, cv::Scalar(0));
  const ChunkFrame low{cf.x0, cf.y0};
  each_cell(cx, cy, seed_, 4, [&](int i, int j, std::uint64_t h) {
    if (rnd(h) < 0.3) {
      const double x = (i + rnd(h)) * kChunkM, y = (j + rnd(h)) * kChunkM;
      cv::circle(shade, low.px(x, y) / 4, low.len(0.8 + 1.2 * rnd(h)) / 4, cv::Scalar(110), cv::FILLED, cv::LINE_AA, kShift);
    }
  });
  if (cv::countNonZero(shade) > 0) {
    cv::GaussianBlur(shade, shade, cv::Size(0, 0), 3);
    cv::Mat big;
    cv::resize(shade, big, tex.size(), 0, 0, cv::INTER_LINEAR);
    cv::Mat keep;
    cv::subtract(cv::Scalar(255), big, keep);  // 255 = no shade
    cv::Mat keep3;
    cv::merge(std::vector<cv::Mat>{keep, keep, keep}, keep3);
    cv::multiply(tex, keep3, tex, 1.0 / 255);
  }
}

}  // namespace skygraph::sim
