// skygraph report: a run folder or a comparison folder as one offline HTML page. What the page
// shows is read from the folder's files (targets.csv, truth.csv, diagnosis.csv, flight.csv,
// drone_truth.csv, stats.json, metrics.json, the overlay video; or a comparison's
// sequences.csv and run folders) — nothing is recomputed by running anything.
#include "cli/report.hpp"

#include <boost/archive/iterators/base64_from_binary.hpp>
#include <boost/archive/iterators/transform_width.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include <skygraph/angles.hpp>
#include <skygraph/csv.hpp>
#include <skygraph/node.hpp>
#include <skygraph/output_file.hpp>

// The page's scripts, inlined at build time (CMake: SKYGRAPH_REPORT_JS and, when npm's vega,
// vega-lite and vega-embed were found, SKYGRAPH_VEGA_JS / _LITE_JS / _EMBED_JS).
#define SKYGRAPH_INCBIN(sym, file)                                                                           \
  __asm__(".pushsection .rodata\n.global " #sym "_begin\n.balign 16\n" #sym "_begin:\n.incbin \"" file "\"\n" \
          ".global " #sym "_end\n" #sym "_end:\n.byte 0\n.popsection\n");                                      \
  extern "C" const char sym##_begin[], sym##_end[];
SKYGRAPH_INCBIN(skygraph_report_js, SKYGRAPH_REPORT_JS)
#if SKYGRAPH_REPORT_PLOTS
SKYGRAPH_INCBIN(skygraph_vega_js, SKYGRAPH_VEGA_JS)
SKYGRAPH_INCBIN(skygraph_vega_lite_js, SKYGRAPH_VEGA_LITE_JS)
SKYGRAPH_INCBIN(skygraph_vega_embed_js, SKYGRAPH_VEGA_EMBED_JS)
#endif

namespace skygraph::cli {

namespace fs = std::filesystem;
using json = nlohmann::json;

bool report_has_plots() { return SKYGRAPH_REPORT_PLOTS; }

std::map<std::string, double> read_diagnosis(const fs::path& file, double& frames, std::vector<std::string>& stages,
                                             double* body_scale) {
  std::map<std::string, double> lost;
  frames = 0;
  if (body_scale) *body_scale = NAN;
  if (!fs::exists(file)) return lost;
  const CsvFile t = read_csv(file);
  // The stage columns, in chain order, between frame and lost_at: eval.truth's list, not a copy.
  const int col = t.require("lost_at");
  if (col > 1) stages.assign(t.header.begin() + 1, t.header.begin() + col);
  // size_alone (newer files): the body_box frames a box of the person's own size would have passed.
  const int alone = t.column("size_alone"), scale = t.column("body_scale");
  std::vector<double> scales;
  for (const auto& r : t.rows) {
    ++frames;
    if (!r.fields[size_t(col)].empty()) lost[r.fields[size_t(col)]] += 1;
    if (alone >= 0 && size_t(alone) < r.fields.size() && r.fields[size_t(alone)] == "1") lost[kSizeAlone] += 1;
    if (scale >= 0 && size_t(scale) < r.fields.size() && !r.fields[size_t(scale)].empty()) scales.push_back(t.number(r, scale));
  }
  if (body_scale && !scales.empty()) *body_scale = median(scales);
  return lost;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
}

namespace {

constexpr size_t kMaxPoints = 1500;     // per plotted series: min and max of each bucket past this
constexpr size_t kMaxThumbnails = 24;  // lost stretches shown as pictures (the longest); all are listed

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string fmt(double v, int digits = 1) {
  if (!std::isfinite(v)) return "–";
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}

std::string base64(const std::vector<uchar>& bytes) {
  using namespace boost::archive::iterators;
  using It = base64_from_binary<transform_width<std::vector<uchar>::const_iterator, 6, 8>>;
  std::string s(It(bytes.begin()), It(bytes.end()));
  return s.append((3 - bytes.size() % 3) % 3, '=');
}

// A series of (x, y) as plot rows {x, y, s}: past kMaxPoints, the min and the max of each bucket
// (in x order), so a 30-minute run keeps its spikes in a page that opens at once.
void add_series(json& rows, const std::vector<std::pair<double, double>>& pts, const std::string& name) {
  const size_t buckets = kMaxPoints / 2;
  if (pts.size() <= kMaxPoints) {
    for (const auto& [x, y] : pts) rows.push_back({{"x", x}, {"y", y}, {"s", name}});
    return;
  }
  for (size_t b = 0; b < buckets; ++b) {
    const size_t lo = pts.size() * b / buckets, hi = pts.size() * (b + 1) / buckets;
    if (lo >= hi) continue;
    auto mn = std::min_element(pts.begin() + long(lo), pts.begin() + long(hi), [](auto& a, auto& c) { return a.second < c.second; });
    auto mx = std::max_element(pts.begin() + long(lo), pts.begin() + long(hi), [](auto& a, auto& c) { return a.second < c.second; });
    if (mn > mx) std::swap(mn, mx);
    rows.push_back({{"x", mn->first}, {"y", mn->second}, {"s", name}});
    if (mx != mn) rows.push_back({{"x", mx->first}, {"y", mx->second}, {"s", name}});
  }
}

// A path in pieces (a piece ends where the point is missing for a frame): every k-th point past
// kMaxPoints, each piece its own line (g) so a gap is not drawn as a jump.
void add_path(json& rows, const std::vector<std::vector<cv::Point2d>>& pieces, const std::string& name) {
  size_t total = 0;
  for (const auto& p : pieces) total += p.size();
  const size_t step = std::max<size_t>(1, (total + kMaxPoints - 1) / kMaxPoints);
  size_t o = 0, g = 0;
  for (const auto& p : pieces) {
    for (size_t i = 0; i < p.size(); ++i, ++o)
      if (i % step == 0 || i + 1 == p.size()) rows.push_back({{"x", p[i].x}, {"y", p[i].y}, {"s", name}, {"o", o}, {"g", name + std::to_string(g)}});
    ++g;
  }
}

json read_json(const fs::path& f) {
  std::ifstream in(f);
  if (!in) throw Error("cannot read " + f.string());
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw Error(f.string() + ": not JSON (" + e.what() + ")");
  }
}

// A Vega-Lite plot placed in the page: its container and its spec (the page's script embeds it).
struct Page {
  std::string title, kind;
  std::ostringstream body;
  json plots = json::array();
  void plot(const std::string& id, json spec, bool sortable = false) {
    spec["$schema"] = "https://vega.github.io/schema/vega-lite/v6.json";
    plots.push_back({{"id", id}, {"spec", std::move(spec)}, {"sortable", sortable}});
    body << "<div class=\"plot\" id=\"" << id << "\"></div>\n";
  }
};

// A table: cells are text; `num` (when finite) is what the column sorts by and what "best" compares.
struct Table {
  std::vector<std::string> head;
  struct Cell { std::string text; double num = NAN; bool best = false; };
  std::vector<std::vector<Cell>> rows;
  std::vector<std::string> row_class;
  // Bold the highest (or, `lowest`, the lowest) finite value of column c among rows with `eligible`.
  void mark_best(size_t c, bool lowest, const std::vector<bool>& eligible) {
    double best = NAN;
    for (size_t r = 0; r < rows.size(); ++r)
      if (eligible[r] && c < rows[r].size() && std::isfinite(rows[r][c].num) &&
          (!std::isfinite(best) || (lowest ? rows[r][c].num < best : rows[r][c].num > best)))
        best = rows[r][c].num;
    size_t eligible_rows = size_t(std::count(eligible.begin(), eligible.end(), true));
    if (eligible_rows < 2) return;
    for (size_t r = 0; r < rows.size(); ++r)
      if (eligible[r] && c < rows[r].size() && rows[r][c].num == best) rows[r][c].best = true;
  }
  std::string html(bool sortable = true) const {
    std::ostringstream o;
    o << "<table" << (sortable ? " class=\"sortable\"" : "") << "><thead><tr>";
    for (const auto& h : head) o << "<th>" << esc(h) << "</th>";
    o << "</tr></thead><tbody>\n";
    for (size_t r = 0; r < rows.size(); ++r) {
      o << "<tr" << (r < row_class.size() && !row_class[r].empty() ? " class=\"" + row_class[r] + "\"" : "") << ">";
      for (const auto& c : rows[r]) {
        o << "<td" << (std::isfinite(c.num) ? " data-v=\"" + fmt(c.num, 6) + "\"" : "") << (c.best ? " class=\"best\"" : "")
          << ">" << esc(c.text) << "</td>";
      }
      o << "</tr>\n";
    }
    o << "</tbody></table>\n";
    return o.str();
  }
};

Table::Cell num_cell(double v, int digits = 1, const std::string& suffix = "") {
  return {std::isfinite(v) ? fmt(v, digits) + suffix : "–", v, false};
}

// ---------------------------------------------------------------------------------------------
// One run.

struct FrameRec {
  std::int64_t frame = 0;
  int video_index = -1;  // which picture of the run's video (the n-th row of targets.csv)
  bool truth = false, visible = false, moving = false;
  double tx = 0, ty = 0, tr = 0, tdir = 0, tbx = 0, tby = 0, tbw = 0, tbh = 0, tba = 0;
  bool est = false, present = false;
  double ex = 0, ey = 0, er = 0, edir = 0, ebx = 0, eby = 0, ebw = 0, ebh = 0, eba = 0;
  int diag = -1;  // diagnosis.csv: 1 tracked, 0 lost (lost_at named), -1 no row
  std::string lost_at;
  bool lost() const {
    if (!visible) return false;
    if (diag >= 0) return diag == 0;
    return !(present && std::hypot(ex - tx, ey - ty) <= tr);  // no diagnosis: the head criterion
  }
};

struct Stretch { std::int64_t from, to; int first_video_index; std::string lost_at; };

void draw_box(cv::Mat& img, double cx, double cy, double w, double h, double angle_ccw, const cv::Scalar& c, double s) {
  cv::Point2f pts[4];
  cv::RotatedRect({float(cx * s), float(cy * s)}, {float(w * s), float(h * s)}, float(-angle_ccw)).points(pts);
  for (int i = 0; i < 4; ++i) cv::line(img, pts[i], pts[(i + 1) % 4], c, 1, cv::LINE_AA);
}

// The first picture of each chosen stretch from the run's video, truth (magenta) and estimate
// (green) drawn, as inline JPEGs.
std::string thumbnails(const fs::path& video, const std::vector<Stretch>& all, const std::map<std::int64_t, FrameRec>& recs,
                       size_t& shown) {
  shown = 0;
  std::vector<Stretch> pick = all;
  std::sort(pick.begin(), pick.end(), [](const Stretch& a, const Stretch& b) { return a.to - a.from > b.to - b.from; });
  if (pick.size() > kMaxThumbnails) pick.resize(kMaxThumbnails);
  std::sort(pick.begin(), pick.end(), [](const Stretch& a, const Stretch& b) { return a.from < b.from; });
  cv::VideoCapture cap;
  if (video.empty() || !cap.open(video.string(), cv::CAP_FFMPEG)) return {};
  std::ostringstream o;
  for (const auto& s : pick) {
    if (s.first_video_index < 0 || !cap.set(cv::CAP_PROP_POS_FRAMES, s.first_video_index)) continue;
    cv::Mat img;
    if (!cap.read(img) || img.empty()) continue;
    const double k = 240.0 / img.cols;
    cv::resize(img, img, {}, k, k, cv::INTER_AREA);
    const FrameRec& r = recs.at(s.from);
    const cv::Scalar magenta(255, 0, 255), green(60, 220, 60);
    if (r.truth) {
      cv::circle(img, {int(r.tx * k), int(r.ty * k)}, std::max(2, int(r.tr * k)), magenta, 1, cv::LINE_AA);
      draw_box(img, r.tbx, r.tby, r.tbw, r.tbh, r.tba, magenta, k);
    }
    if (r.present) {
      cv::drawMarker(img, {int(r.ex * k), int(r.ey * k)}, green, cv::MARKER_CROSS, 10, 1);
      draw_box(img, r.ebx, r.eby, r.ebw, r.ebh, r.eba, green, k);
    }
    std::vector<uchar> jpg;
    cv::imencode(".jpg", img, jpg, {cv::IMWRITE_JPEG_QUALITY, 80});
    o << "<figure><img alt=\"frame " << s.from << "\" src=\"data:image/jpeg;base64," << base64(jpg) << "\"><figcaption>frames "
      << s.from << "–" << s.to << (s.lost_at.empty() ? "" : ", lost at " + esc(s.lost_at)) << "</figcaption></figure>\n";
    ++shown;
  }
  return o.str();
}

fs::path run_video(const fs::path& dir) {
  for (const char* n : {"overlay.avi", "overlay.mp4", "overlay.mkv", "video.avi", "video.mp4"})
    if (fs::exists(dir / n)) return dir / n;
  return {};
}

void run_page(const fs::path& dir, Page& pg) {
  pg.kind = "run";
  std::map<std::int64_t, FrameRec> recs;
  auto& out = pg.body;
  // --- what the run wrote
  json metrics;
  if (fs::exists(dir / "metrics.json")) metrics = read_json(dir / "metrics.json");
  if (fs::exists(dir / "targets.csv")) {
    const CsvFile t = read_csv(dir / "targets.csv");
    const int f = t.require("frame"), p = t.require("present"), hx = t.require("head_x"), hy = t.require("head_y"),
              hr = t.require("head_r"), bx = t.require("body_cx"), by = t.require("body_cy"), bw = t.require("body_w"),
              bh = t.require("body_h"), ba = t.require("body_angle_deg"), d = t.require("direction_deg");
    int n = 0;
    for (const auto& row : t.rows) {
      FrameRec& r = recs[std::int64_t(t.number(row, f))];
      r.frame = std::int64_t(t.number(row, f));
      r.video_index = n++;
      r.est = true;
      r.present = t.number(row, p) != 0;
      if (!r.present) continue;
      r.ex = t.number_or(row, hx, 0), r.ey = t.number_or(row, hy, 0), r.er = t.number_or(row, hr, 0);
      r.ebx = t.number_or(row, bx, 0), r.eby = t.number_or(row, by, 0), r.ebw = t.number_or(row, bw, 0);
      r.ebh = t.number_or(row, bh, 0), r.eba = t.number_or(row, ba, 0), r.edir = t.number_or(row, d, 0);
    }
  }
  std::set<int> people;
  if (fs::exists(dir / "truth.csv")) {
    const CsvFile t = read_csv(dir / "truth.csv");
    const int f = t.require("frame"), id = t.require("person_id"), tg = t.require("is_target"), vis = t.require("visible"),
              hx = t.require("head_x"), hy = t.require("head_y"), hr = t.require("head_r"), bx = t.require("body_cx"),
              by = t.require("body_cy"), bw = t.require("body_w"), bh = t.require("body_h"), ba = t.require("body_angle_deg"),
              d = t.require("direction_deg"), mv = t.require("moving");
    for (const auto& row : t.rows) {
      people.insert(int(t.number(row, id)));
      if (t.number(row, tg) == 0) continue;
      FrameRec& r = recs[std::int64_t(t.number(row, f))];
      r.frame = std::int64_t(t.number(row, f));
      r.truth = true, r.visible = t.number(row, vis) != 0, r.moving = t.number(row, mv) != 0;
      r.tx = t.number(row, hx), r.ty = t.number(row, hy), r.tr = t.number(row, hr), r.tdir = t.number(row, d);
      r.tbx = t.number(row, bx), r.tby = t.number(row, by), r.tbw = t.number(row, bw), r.tbh = t.number(row, bh);
      r.tba = t.number(row, ba);
    }
  }
  if (fs::exists(dir / "diagnosis.csv")) {
    const CsvFile t = read_csv(dir / "diagnosis.csv");
    const int f = t.require("frame"), l = t.require("lost_at");
    for (const auto& row : t.rows) {
      FrameRec& r = recs[std::int64_t(t.number(row, f))];
      r.lost_at = row.fields[size_t(l)];
      r.diag = r.lost_at.empty() ? 1 : 0;
    }
  }
  struct Pose { double t, x, y, z; bool view; std::array<double, 6> a; };
  std::map<std::int64_t, Pose> drone;
  if (fs::exists(dir / "drone_truth.csv")) {
    const CsvFile t = read_csv(dir / "drone_truth.csv");
    const int f = t.require("frame"), x = t.require("x_m"), y = t.require("y_m"), z = t.require("z_m"), ts = t.column("time_s");
    int a[6];
    const char* names[] = {"u_x", "u_y", "u_0", "v_x", "v_y", "v_0"};
    for (int k = 0; k < 6; ++k) a[k] = t.column(names[k]);
    for (const auto& row : t.rows) {
      Pose p{ts >= 0 ? t.number_or(row, ts, NAN) : NAN, t.number(row, x), t.number(row, y), t.number(row, z), a[5] >= 0, {}};
      for (int k = 0; k < 6 && p.view; ++k) {
        p.view = a[k] >= 0 && !row.fields[size_t(a[k])].empty();
        if (p.view) p.a[size_t(k)] = t.number(row, a[k]);
      }
      drone[std::int64_t(t.number(row, f))] = p;
    }
  }
  struct Flight { double alt, roll, pitch, gaz, yaw; std::string state; };
  std::map<std::int64_t, Flight> flight;
  if (fs::exists(dir / "flight.csv")) {
    const CsvFile t = read_csv(dir / "flight.csv");
    const int f = t.require("frame"), st = t.require("state"), ro = t.require("roll"), pi = t.require("pitch"),
              gz = t.require("gaz"), yw = t.require("yaw"), al = t.require("altitude_m");
    for (const auto& row : t.rows)
      flight[std::int64_t(t.number(row, f))] = {t.number_or(row, al, NAN), t.number_or(row, ro, 0), t.number_or(row, pi, 0),
                                                t.number_or(row, gz, 0), t.number_or(row, yw, 0), row.fields[size_t(st)]};
  }
  json stats;
  if (fs::exists(dir / "stats.json")) stats = read_json(dir / "stats.json");
  if (recs.empty() && flight.empty() && stats.is_null())
    throw Error(dir.string() + ": no targets.csv, truth.csv, flight.csv or stats.json: not a run folder");

  // --- summary
  out << "<h2>Summary</h2>\n<table><tbody>\n";
  auto kv = [&](const std::string& k, const std::string& v) { out << "<tr><th>" << esc(k) << "</th><td>" << esc(v) << "</td></tr>\n"; };
  if (!metrics.is_null()) {
    kv("frames with the target visible", std::to_string(metrics.value("frames", 0)));
    kv("head detection", fmt(100 * metrics.value("head_sr", 0.0)) + " %");
    kv("tracking", fmt(100 * metrics.value("tracking_sr", 0.0)) + " %");
    kv("direction within 10°", fmt(100 * metrics.value("direction_sr", 0.0)) + " %");
    if (metrics.contains("episode_end"))
      kv("episode", std::string(metrics.value("episode_success", false) ? "success" : "failure") + " (" +
                        metrics.value("episode_end", std::string()) + ")");
  }
  if (!stats.is_null()) {
    kv("ticks", std::to_string(stats.value("ticks", 0)));
    kv("wall time", fmt(stats.value("wall_s", 0.0), 2) + " s");
    if (stats.contains("frame_work_p50_ms"))
      kv("ms/frame p50 / p95 (the method's nodes)", fmt(stats.value("frame_work_p50_ms", 0.0), 2) + " / " +
                                                     fmt(stats.value("frame_work_p95_ms", 0.0), 2));
  }
  kv("people in the truth", std::to_string(people.size()));
  out << "</tbody></table>\n";

  // --- lost stretches: runs of frames with the target visible and not tracked (any other frame ends one)
  std::vector<Stretch> stretches;
  bool open = false;
  for (const auto& [f, r] : recs) {
    if (!r.lost()) open = false;
    else if (open) stretches.back().to = f;
    else stretches.push_back({f, f, r.video_index, r.lost_at}), open = true;
  }

  // --- trajectory
  bool ground = !drone.empty();
  for (const auto& [f, p] : drone) ground = ground && p.view;
  json traj = json::array();
  {
    using Pieces = std::vector<std::vector<cv::Point2d>>;
    Pieces truth_path(1), track_path(1), drone_path(1), lost_pts(1);
    auto to_ground = [&](const Pose& p, double u, double v) {  // image pixels -> world metres: the view inverted
      const cv::Matx22d A(p.a[0], p.a[1], p.a[3], p.a[4]);
      const cv::Vec2d w = A.inv() * cv::Vec2d(u - p.a[2], v - p.a[5]);
      return cv::Point2d(w[0], w[1]);
    };
    // A point of this frame, or the end of the current piece.
    auto put = [](Pieces& p, bool have, cv::Point2d v) {
      if (have) p.back().push_back(v);
      else if (!p.back().empty()) p.emplace_back();
    };
    for (const auto& [f, r] : recs) {
      auto pose = drone.find(f);
      if (ground && pose == drone.end()) continue;
      auto at = [&](double u, double v) { return ground ? to_ground(pose->second, u, v) : cv::Point2d(u, -v); };
      put(truth_path, r.truth && r.visible, r.truth ? at(r.tx, r.ty) : cv::Point2d());
      put(track_path, r.present, r.present ? at(r.ex, r.ey) : cv::Point2d());
      put(lost_pts, r.lost(), r.lost() ? at(r.tx, r.ty) : cv::Point2d());
    }
    for (const auto& [f, p] : drone) drone_path.back().emplace_back(p.x, p.y);
    add_path(traj, truth_path, "person (truth)");
    add_path(traj, track_path, "tracked");
    if (ground) add_path(traj, drone_path, "drone");
    add_path(traj, lost_pts, "lost");
  }
  if (!traj.empty()) {
    // One scale for both axes (a metre is as long across as down), around everything drawn.
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (const auto& p : traj) {
      const double x = p["x"], y = p["y"];
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    const double W = 640, H = 420, k = std::max({(x1 - x0) / W, (y1 - y0) / H, 1e-6}) * 1.08;
    const json xdom = {{"domain", {(x0 + x1) / 2 - k * W / 2, (x0 + x1) / 2 + k * W / 2}}, {"nice", false}, {"zero", false}};
    const json ydom = {{"domain", {(y0 + y1) / 2 - k * H / 2, (y0 + y1) / 2 + k * H / 2}}, {"nice", false}, {"zero", false}};
    out << "<h2>Trajectory</h2>\n<p>" << (ground ? "On the ground, metres (world frame; the drone's true path from drone_truth.csv)."
                                                 : "In the picture, pixels (y up): the run has no drone pose with its camera view.")
        << " Red: where the target was visible and lost.</p>\n";
    pg.plot("trajectory",
            {{"width", 640}, {"height", 420}, {"data", {{"values", traj}}},
             {"layer",
              json::array({{{"transform", json::array({{{"filter", "datum.s != 'lost'"}}})},
                            {"mark", {{"type", "line"}, {"strokeWidth", 1.5}}},
                            {"encoding",
                             {{"x", {{"field", "x"}, {"type", "quantitative"}, {"scale", xdom}, {"title", ground ? "x (m)" : "u (px)"}}},
                              {"y", {{"field", "y"}, {"type", "quantitative"}, {"scale", ydom}, {"title", ground ? "y (m)" : "−v (px)"}}},
                              {"order", {{"field", "o"}}}, {"detail", {{"field", "g"}}},
                              {"color", {{"field", "s"}, {"type", "nominal"}, {"title", nullptr},
                                         {"scale", {{"domain", json::array({"person (truth)", "tracked", "drone", "lost"})},
                                                    {"range", json::array({"#1f77b4", "#2ca02c", "#7f7f7f", "#d62728"})}}}}}}}},
                           {{"transform", json::array({{{"filter", "datum.s == 'lost'"}}})},
                            {"mark", {{"type", "circle"}, {"size", 14}, {"color", "#d62728"}}},
                            {"encoding", {{"x", {{"field", "x"}, {"type", "quantitative"}}}, {"y", {{"field", "y"}, {"type", "quantitative"}}}}}}})}});
  }

  // --- over time
  std::vector<std::pair<double, double>> err, derr, alt, roll, pitch, gaz, yaw;
  for (const auto& [f, r] : recs) {
    if (r.visible && r.present) err.emplace_back(double(f), std::hypot(r.ex - r.tx, r.ey - r.ty));
    if (r.visible && r.present && r.moving) derr.emplace_back(double(f), angle_between(r.edir, r.tdir));
  }
  for (const auto& [f, fl] : flight) {
    if (std::isfinite(fl.alt)) alt.emplace_back(double(f), fl.alt);
    roll.emplace_back(double(f), fl.roll), pitch.emplace_back(double(f), fl.pitch);
    gaz.emplace_back(double(f), fl.gaz), yaw.emplace_back(double(f), fl.yaw);
  }
  if (flight.empty())
    for (const auto& [f, p] : drone) alt.emplace_back(double(f), p.z);
  const json xframe = {{"field", "x"}, {"type", "quantitative"}, {"title", "frame"}};
  auto line_plot = [&](const std::string& id, const std::string& ytitle, json rows, json extra_layers = json::array()) {
    json layers = json::array({{{"mark", {{"type", "line"}, {"strokeWidth", 1}}},
                                {"encoding", {{"x", xframe}, {"y", {{"field", "y"}, {"type", "quantitative"}, {"title", ytitle}}},
                                              {"color", {{"field", "s"}, {"type", "nominal"}, {"title", nullptr}}}}}}});
    for (auto& l : extra_layers) layers.push_back(l);
    pg.plot(id, {{"width", 760}, {"height", 160}, {"data", {{"values", std::move(rows)}}}, {"layer", layers}});
  };
  if (!err.empty() || !derr.empty() || !alt.empty() || !stretches.empty()) out << "<h2>Over time</h2>\n";
  if (!err.empty()) {
    json rows = json::array();
    add_series(rows, err, "head position error");
    out << "<h3>Position error (px, tracked head to the true head)</h3>\n";
    line_plot("error_px", "px", rows);
  }
  if (!derr.empty()) {
    json rows = json::array();
    add_series(rows, derr, "direction error");
    out << "<h3>Direction error (°; success below the 10° line)</h3>\n";
    line_plot("error_deg", "degrees", rows,
              json::array({{{"data", {{"values", json::array({{{"y", 10}}})}}}, {"mark", {{"type", "rule"}, {"color", "#d62728"}, {"strokeDash", {4, 3}}}},
                            {"encoding", {{"y", {{"field", "y"}, {"type", "quantitative"}}}}}}}));
  }
  // Present / lost, with the controller's states, as stretches.
  json strip = json::array();
  if (!recs.empty()) {
    std::int64_t from = recs.begin()->first;
    // Without a truth (a real flight) the strip says what the chain reported, not whether it was right.
    const bool truth = std::any_of(recs.begin(), recs.end(), [](const auto& kv) { return kv.second.truth; });
    auto tag = [truth](const FrameRec& r) {
      if (!truth) return std::string(r.present ? "present" : "not present");
      return !r.visible ? std::string("out of view") : r.lost() ? "lost" : "tracked";
    };
    std::string cur = tag(recs.begin()->second);
    std::int64_t last = from;
    for (const auto& [f, r] : recs) {
      const std::string t = tag(r);
      if (t != cur) strip.push_back({{"from", from}, {"to", last + 1}, {"v", cur}, {"row", "target"}}), from = f, cur = t;
      last = f;
    }
    strip.push_back({{"from", from}, {"to", last + 1}, {"v", cur}, {"row", "target"}});
  }
  if (!flight.empty()) {
    std::int64_t from = flight.begin()->first, last = from;
    std::string cur = flight.begin()->second.state;
    for (const auto& [f, fl] : flight) {
      if (fl.state != cur) strip.push_back({{"from", from}, {"to", last + 1}, {"v", cur}, {"row", "controller"}}), from = f, cur = fl.state;
      last = f;
    }
    strip.push_back({{"from", from}, {"to", last + 1}, {"v", cur}, {"row", "controller"}});
  }
  if (!strip.empty()) {
    out << "<h3>Target present / lost" << (flight.empty() ? "" : ", and the controller's state") << "</h3>\n";
    // Two layers with their own colours: the target's three states fixed (green / red / grey),
    // the controller's states from the default scheme.
    auto strip_layer = [](const std::string& row, json color) {
      return json{{"transform", json::array({{{"filter", "datum.row == '" + row + "'"}}})},
                  {"mark", "rect"},
                  {"encoding",
                   {{"x", {{"field", "from"}, {"type", "quantitative"}, {"title", "frame"}}},
                    {"x2", {{"field", "to"}}},
                    {"y", {{"field", "row"}, {"type", "nominal"}, {"title", nullptr}}},
                    {"color", std::move(color)},
                    {"tooltip", json::array({{{"field", "v"}}, {{"field", "from"}}, {{"field", "to"}}})}}}};
    };
    json layers = json::array({strip_layer("target", {{"field", "v"}, {"type", "nominal"}, {"title", "target"},
                                                      {"scale", {{"domain", {"tracked", "lost", "out of view", "present", "not present"}},
                                                                 {"range", {"#2ca02c", "#d62728", "#bbbbbb", "#2ca02c", "#d62728"}}}}})});
    if (!flight.empty()) layers.push_back(strip_layer("controller", {{"field", "v"}, {"type", "nominal"}, {"title", "controller"}}));
    pg.plot("strip", {{"width", 760}, {"height", flight.empty() ? 30 : 60}, {"data", {{"values", strip}}}, {"layer", layers},
                      {"resolve", {{"scale", {{"color", "independent"}}}}}});
  }
  if (!alt.empty()) {
    json rows = json::array();
    add_series(rows, alt, flight.empty() ? "altitude (true)" : "altitude (navdata)");
    out << "<h3>Altitude (m)</h3>\n";
    line_plot("altitude", "m", rows);
  }
  if (!flight.empty()) {
    json rows = json::array();
    add_series(rows, roll, "roll"), add_series(rows, pitch, "pitch"), add_series(rows, gaz, "gaz"), add_series(rows, yaw, "yaw");
    out << "<h3>Stick commands (−1 … 1)</h3>\n";
    line_plot("sticks", "stick", rows);
  }

  // --- failure frames
  if (!stretches.empty()) {
    size_t shown = 0;
    const std::string thumbs = thumbnails(run_video(dir), stretches, recs, shown);
    out << "<h2>Where it was lost</h2>\n<p>" << stretches.size() << " stretch" << (stretches.size() == 1 ? "" : "es")
        << " with the target visible and not tracked";
    if (shown) out << "; the first picture of " << (shown < stretches.size() ? "the " + std::to_string(shown) + " longest" : "each")
                   << " (magenta: truth, green: estimate)";
    else out << (run_video(dir).empty() ? " (no video in the folder to take pictures from)" : "");
    out << ".</p>\n<div class=\"thumbs\">" << thumbs << "</div>\n";
    Table t;
    t.head = {"from frame", "to frame", "frames", "lost first at"};
    for (const auto& s : stretches)
      t.rows.push_back({num_cell(double(s.from), 0), num_cell(double(s.to), 0), num_cell(double(s.to - s.from + 1), 0),
                        {s.lost_at.empty() ? "–" : s.lost_at, NAN, false}});
    out << "<details><summary>every stretch</summary>" << t.html() << "</details>\n";
  }

  // --- timing
  if (!stats.is_null() && stats.contains("nodes")) {
    json hist = json::array();
    Table t;
    t.head = {"node", "type", "thread", "calls", "skipped", "mean µs", "p50 µs", "p95 µs", "rate Hz", "latency p95 ms"};
    for (const auto& n : stats["nodes"]) {
      t.rows.push_back({{n.value("name", std::string()), NAN, false}, {n.value("type", std::string()), NAN, false},
                        {n.value("thread", std::string()), NAN, false}, num_cell(n.value("calls", 0.0), 0),
                        num_cell(n.value("skipped", 0.0), 0), num_cell(n.value("mean_us", 0.0)), num_cell(n.value("p50_us", 0.0)),
                        num_cell(n.value("p95_us", 0.0)), num_cell(n.value("rate_hz", 0.0)),
                        n.contains("latency_p95_ms") ? num_cell(n.value("latency_p95_ms", 0.0), 2) : Table::Cell{"–", NAN, false}});
      if (n.contains("latency_bins")) {
        const double w = n.value("latency_bin_ms", 1.0);
        const double over = n.value("latency_over", 0.0);
        // The slow tail past the bins, named in the panel's title (kept out of the axis).
        const std::string sink = n.value("name", std::string()) +
                                 (over > 0 ? " (" + fmt(over, 0) + " above " + fmt(w * 40, 1) + " ms, max " + fmt(n.value("latency_max_ms", 0.0), 1) + ")" : "");
        int b = 0;
        for (const auto& c : n["latency_bins"]) {
          hist.push_back({{"sink", sink}, {"lo", w * b}, {"hi", w * (b + 1)}, {"n", c}});
          ++b;
        }
      }
    }
    out << "<h2>Time</h2>\n";
    if (!hist.empty()) {
      out << "<h3>Latency per sink (source emission → end of the sink's call)</h3>\n";
      // Small multiples, one per sink, each with its own scales.
      pg.plot("latency", {{"data", {{"values", hist}}}, {"columns", 3},
                          {"facet", {{"field", "sink"}, {"type", "nominal"}, {"title", nullptr}}},
                          {"spec", {{"mark", "rect"}, {"width", 240}, {"height", 120},
                                    {"encoding", {{"x", {{"field", "lo"}, {"type", "quantitative"}, {"title", "ms"}}},
                                                  {"x2", {{"field", "hi"}}},
                                                  {"y", {{"field", "n"}, {"type", "quantitative"}, {"title", "calls"}}}}}}},
                          {"resolve", {{"scale", {{"x", "independent"}, {"y", "independent"}}}}}});
    }
    out << "<h3>Per node</h3>\n" << t.html();
  }
}

// ---------------------------------------------------------------------------------------------
// A comparison.

// The study's figures (DESIGN.md), beside ours.
struct Study { double head3, head4, one, several, dir_one, dir_several; std::string episodes; };
const std::map<std::string, Study> kStudy = {
    {"simple", {97.2, 95.8, 98.7, 97.8, 98.1, 96.5, "80 % (40/50)"}},
    {"cluttered", {86.6, 82.7, 94.3, 91.2, 95.7, 93.2, "68 % (27/40)"}},
    {"outdoors", {77.4, 72.6, 90.2, 88.3, 93.6, 91.4, "not tried"}},
};

struct Seq {
  std::string row, sequence, ground, people, log, dir;
  double altitude = NAN;  // median true altitude (drone_truth.csv), to 0.5 m
  int exit = 0;
  double frames = 0, head = 0, track = 0, direction = 0, ms50 = 0, ms95 = 0;
  int episode = -1;  // closed loop (flight.csv in the folder): 1 success, 0 failure
  std::map<std::string, double> lost;
  double diag_frames = 0;
};

std::string tail(const fs::path& f, size_t lines) {
  std::ifstream in(f);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  std::string o;
  for (size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) o += all[i] + "\n";
  return o;
}

// What each run folder says beyond sequences.csv: altitude, people, episode, diagnosis.
void read_folder(Seq& s, const fs::path& d, std::vector<std::string>& stages) {
  if (fs::exists(d / "drone_truth.csv")) {
    const CsvFile t = read_csv(d / "drone_truth.csv");
    const int z = t.require("z_m");
    std::vector<double> v;
    for (const auto& r : t.rows) v.push_back(t.number(r, z));
    if (!v.empty()) {
      std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
      s.altitude = std::round(v[v.size() / 2] * 2) / 2;
    }
  }
  if (fs::exists(d / "truth.csv")) {
    const CsvFile t = read_csv(d / "truth.csv");
    const int id = t.require("person_id");
    std::set<std::string> ids;
    for (const auto& r : t.rows) ids.insert(r.fields[size_t(id)]);
    s.people = ids.size() > 1 ? "several" : "one";
  }
  if (fs::exists(d / "flight.csv") && fs::exists(d / "metrics.json")) {
    const json m = read_json(d / "metrics.json");
    if (m.contains("episode_success")) s.episode = m["episode_success"].get<bool>() ? 1 : 0;
  }
  std::vector<std::string> st;
  s.lost = read_diagnosis(d / "diagnosis.csv", s.diag_frames, st);
  if (stages.empty()) stages = st;
}

void compare_page(const fs::path& dir, Page& pg) {
  pg.kind = "compare";
  auto& out = pg.body;
  const CsvFile t = read_csv(dir / "sequences.csv");
  const int g = t.require("graph"), sq = t.require("sequence"), gr = t.require("ground"), ex = t.require("exit"),
            fr = t.require("frames"), hd = t.require("head_sr"), tr = t.require("tracking_sr"), di = t.require("direction_sr"),
            m50 = t.require("ms_p50"), m95 = t.require("ms_p95"), rd = t.column("run_dir");
  std::vector<std::string> params(t.header.begin() + g + 1, t.header.begin() + sq);  // swept parameters
  std::vector<Seq> seqs;
  std::vector<std::string> rows, stages;
  for (const auto& r : t.rows) {
    Seq s;
    s.row = r.fields[size_t(g)];
    std::string combo;
    for (int k = g + 1; k < sq; ++k) combo += (combo.empty() ? "" : ", ") + t.header[size_t(k)] + "=" + r.fields[size_t(k)];
    if (!combo.empty()) s.row += " [" + combo + "]";
    s.sequence = r.fields[size_t(sq)], s.ground = r.fields[size_t(gr)];
    s.exit = int(t.number(r, ex));
    s.frames = t.number(r, fr), s.head = 100 * t.number(r, hd), s.track = 100 * t.number(r, tr);
    s.direction = 100 * t.number(r, di), s.ms50 = t.number(r, m50), s.ms95 = t.number(r, m95);
    const fs::path d = rd >= 0 && !r.fields[size_t(rd)].empty() ? dir / r.fields[size_t(rd)] : dir / "runs" / r.fields[size_t(g)] / s.sequence;
    s.dir = fs::relative(d, dir).string();
    if (s.exit != 0) s.log = fs::exists(d / "log.txt") ? tail(d / "log.txt", 6) : "(no log.txt in " + d.string() + ")";
    else {
      try {
        read_folder(s, d, stages);
      } catch (const std::exception& e) {
        s.log = e.what();  // a folder that cannot be read is named, not skipped silently
      }
    }
    if (std::find(rows.begin(), rows.end(), s.row) == rows.end()) rows.push_back(s.row);
    seqs.push_back(std::move(s));
  }
  if (seqs.empty()) throw Error((dir / "sequences.csv").string() + ": no rows");
  std::vector<std::string> grounds;
  for (const char* gname : {"simple", "cluttered", "outdoors"})
    if (std::any_of(seqs.begin(), seqs.end(), [&](const Seq& s) { return s.ground == gname; })) grounds.push_back(gname);
  for (const auto& s : seqs)
    if (std::find(grounds.begin(), grounds.end(), s.ground) == grounds.end()) grounds.push_back(s.ground);
  std::vector<bool> complete(rows.size() + 1, true);  // rows without a failed cell (the study row last)
  for (size_t r = 0; r < rows.size(); ++r)
    complete[r] = std::none_of(seqs.begin(), seqs.end(), [&](const Seq& s) { return s.row == rows[r] && s.exit != 0; });
  complete.back() = false;  // the study is shown, not ranked
  const size_t failed = size_t(std::count_if(seqs.begin(), seqs.end(), [](const Seq& s) { return s.exit != 0; }));

  out << "<p>" << rows.size() << " row" << (rows.size() == 1 ? "" : "s") << " × "
      << seqs.size() / std::max<size_t>(1, rows.size()) << " sequences = " << seqs.size() << " runs";
  if (!params.empty()) {
    out << "; swept:";
    for (const auto& p : params) out << " <code>" << esc(p) << "</code>";
  }
  out << ". Success rates in %, frame-weighted over the sequences; <b>bold</b>: the best row of a column (rows with a "
         "failed run are not ranked); the study's figures (its real footage) in the last row.</p>\n";
  if (failed) {
    out << "<div class=\"failures\"><h2>Failed runs (" << failed << ")</h2>\n";
    for (const auto& s : seqs)
      if (s.exit != 0)
        out << "<p><b>" << esc(s.row) << " / " << esc(s.sequence) << "</b>: exit " << s.exit << " — <code>" << esc(s.dir)
            << "/log.txt</code></p><pre>" << esc(s.log) << "</pre>\n";
    out << "</div>\n";
  }
  for (const auto& s : seqs)
    if (s.exit == 0 && !s.log.empty())
      out << "<p class=\"warn\">" << esc(s.row) << " / " << esc(s.sequence) << ": " << esc(s.log) << "</p>\n";

  // Frame-weighted SR of one row over the sequences that pass `keep`.
  auto weighted = [&](const std::string& row, auto keep, double Seq::*v) {
    double sum = 0, n = 0;
    for (const auto& s : seqs)
      if (s.row == row && s.exit == 0 && keep(s)) sum += s.*v * s.frames, n += s.frames;
    return n > 0 ? sum / n : NAN;
  };
  auto study_table = [&](const std::string& title, double Seq::*v, bool by_altitude) {
    Table tab;
    tab.head = {"graph"};
    struct Col { std::string ground, sub; double alt; };
    std::vector<Col> cols;
    for (const auto& gname : grounds) {
      if (by_altitude) {
        std::set<double> alts;
        for (const auto& s : seqs)
          if (s.ground == gname && s.exit == 0) alts.insert(s.altitude);
        for (double a : alts) cols.push_back({gname, std::isfinite(a) ? fmt(a, 1) + " m" : "altitude unknown", a});
      } else {
        for (const char* p : {"one", "several"})
          if (std::any_of(seqs.begin(), seqs.end(), [&](const Seq& s) { return s.ground == gname && s.people == p; }))
            cols.push_back({gname, p, NAN});
      }
    }
    for (const auto& c : cols) tab.head.push_back(c.ground + ", " + c.sub);
    for (const auto& row : rows) {
      tab.rows.push_back({{row, NAN, false}});
      for (const auto& c : cols)
        tab.rows.back().push_back(num_cell(weighted(row, [&](const Seq& s) {
          return s.ground == c.ground && (by_altitude ? (std::isfinite(c.alt) ? s.altitude == c.alt : !std::isfinite(s.altitude)) : s.people == c.sub);
        }, v)));
    }
    tab.rows.push_back({{"study (its footage)", NAN, false}});
    tab.row_class.assign(rows.size(), "");
    tab.row_class.push_back("study");
    for (const auto& c : cols) {
      double x = NAN;
      if (auto it = kStudy.find(c.ground); it != kStudy.end()) {
        const Study& st = it->second;
        if (v == &Seq::head) x = c.alt == 3 ? st.head3 : c.alt == 4 ? st.head4 : NAN;
        else if (v == &Seq::track) x = c.sub == "one" ? st.one : st.several;
        else x = c.sub == "one" ? st.dir_one : st.dir_several;
      }
      tab.rows.back().push_back(num_cell(x));
    }
    for (size_t c = 1; c < tab.head.size(); ++c) tab.mark_best(c, false, complete);
    out << "<h2>" << title << "</h2>\n" << tab.html();
  };
  study_table("Tracking SR by environment × one / several people", &Seq::track, false);
  study_table("Head detection SR by environment and altitude", &Seq::head, true);
  study_table("Direction SR (within 10°) by environment × one / several people", &Seq::direction, false);
  if (std::any_of(seqs.begin(), seqs.end(), [](const Seq& s) { return s.episode >= 0; })) {
    Table tab;
    tab.head = {"graph"};
    for (const auto& gname : grounds) tab.head.push_back(gname);
    for (const auto& row : rows) {
      tab.rows.push_back({{row, NAN, false}});
      for (const auto& gname : grounds) {
        int k = 0, n = 0;
        for (const auto& s : seqs)
          if (s.row == row && s.ground == gname && s.episode >= 0) k += s.episode, ++n;
        tab.rows.back().push_back(n ? Table::Cell{fmt(100.0 * k / n, 0) + " % (" + std::to_string(k) + "/" + std::to_string(n) + ")", 100.0 * k / n, false}
                                    : Table::Cell{"–", NAN, false});
      }
    }
    tab.rows.push_back({{"study (its drone)", NAN, false}});
    for (const auto& gname : grounds)
      tab.rows.back().push_back({kStudy.count(gname) ? kStudy.at(gname).episodes : "–", NAN, false});
    tab.row_class.assign(rows.size(), ""), tab.row_class.push_back("study");
    for (size_t c = 1; c < tab.head.size(); ++c) tab.mark_best(c, false, complete);
    out << "<h2>Closed-loop episodes (target kept, or re-found, to the end)</h2>\n" << tab.html();
  }
  {
    Table tab;
    tab.head = {"graph", "ms/frame p50", "ms/frame p95", "failed runs"};
    for (const auto& row : rows) {
      std::vector<double> a, b;
      int nf = 0;
      for (const auto& s : seqs)
        if (s.row == row) {
          if (s.exit == 0) a.push_back(s.ms50), b.push_back(s.ms95);
          else ++nf;
        }
      auto med = [](const std::vector<double>& v) { return v.empty() ? double(NAN) : median(v); };
      tab.rows.push_back({{row, NAN, false}, num_cell(med(a), 2), num_cell(med(b), 2), num_cell(nf, 0)});
    }
    std::vector<bool> elig(complete.begin(), complete.end() - 1);
    tab.mark_best(1, true, elig), tab.mark_best(2, true, elig);
    out << "<h2>Time per frame (the method's nodes, median over sequences)</h2>\n" << tab.html();
  }
  // Per sequence: bars, graphs side by side; the sort is the reader's (the page's select). A failed
  // run is a full-height pale red bar named "failed run", so a hole in the chart is never silent.
  json bars = json::array();
  json domain = rows, range = json::array();
  domain.push_back("failed run");
  const char* palette[] = {"#4c78a8", "#f58518", "#54a24b", "#b279a2", "#9d755d", "#72b7b2", "#eeca3b", "#ff9da6", "#bab0ac", "#e45756"};
  for (size_t r = 0; r < rows.size(); ++r) range.push_back(palette[r % 10]);
  range.push_back("#f4a6a6");
  for (const auto& s : seqs)
    bars.push_back({{"row", s.row}, {"sequence", s.sequence}, {"ground", s.ground},
                    {"tracking", s.exit == 0 ? json(s.track) : json(nullptr)}, {"bar", s.exit == 0 ? s.track : 100.0},
                    {"what", s.exit == 0 ? s.row : std::string("failed run")}, {"exit", s.exit}});
  out << "<h2>Tracking SR per sequence</h2>\n";
  const bool many = seqs.size() > 120;
  pg.plot("per_sequence",
          {{"data", {{"values", bars}}},
           {"width", many ? json("container") : json({{"step", std::clamp<size_t>(10 * rows.size(), 12, 60)}})},
           {"height", 220},
           {"mark", {{"type", "bar"}, {"tooltip", {{"content", "data"}}}}},
           {"encoding",
            {{"x", {{"field", "sequence"}, {"type", "nominal"}, {"sort", "ascending"}, {"axis", {{"labelAngle", -60}, {"labelLimit", 160}}}}},
             {"xOffset", {{"field", "row"}, {"type", "nominal"}}},
             {"y", {{"field", "bar"}, {"type", "quantitative"}, {"title", "tracking SR (%)"}, {"scale", {{"domain", {0, 100}}}}}},
             {"color", {{"field", "what"}, {"type", "nominal"}, {"title", "graph"}, {"scale", {{"domain", domain}, {"range", range}}},
                        {"legend", rows.size() > 20 ? json(nullptr) : json::object()}}}}}},
          true);
  {
    Table tab;
    tab.head = {"graph", "sequence", "ground", "people", "altitude", "frames", "head %", "tracking %", "direction %", "exit", "folder"};
    for (const auto& s : seqs) {
      tab.rows.push_back({{s.row, NAN, false}, {s.sequence, NAN, false}, {s.ground, NAN, false}, {s.people, NAN, false},
                          num_cell(s.altitude, 1, " m"), num_cell(s.frames, 0), num_cell(s.exit == 0 ? s.head : NAN),
                          num_cell(s.exit == 0 ? s.track : NAN), num_cell(s.exit == 0 ? s.direction : NAN),
                          num_cell(s.exit, 0), {s.dir, NAN, false}});
      tab.row_class.push_back(s.exit != 0 ? "failed" : "");
    }
    out << "<details><summary>every run (click a column to sort)</summary>" << tab.html() << "</details>\n";
  }
  // The diagnosis: where the target was first lost, share of its visible frames.
  if (!stages.empty()) {
    json d = json::array();
    Table tab;
    tab.head = {"graph"};
    for (const auto& st : stages) tab.head.push_back(st);
    tab.head.push_back("never lost");
    tab.head.push_back("body_box: its size alone");
    for (const auto& row : rows) {
      std::map<std::string, double> lost;
      double frames = 0;
      for (const auto& s : seqs)
        if (s.row == row && s.exit == 0) {
          for (const auto& [k, n] : s.lost) lost[k] += n;
          frames += s.diag_frames;
        }
      if (frames <= 0) continue;
      tab.rows.push_back({{row, NAN, false}});
      double kept = frames;
      for (const auto& st : stages) {
        const double share = 100 * (lost.count(st) ? lost[st] : 0) / frames;
        kept -= lost.count(st) ? lost[st] : 0;
        tab.rows.back().push_back(num_cell(share));
        if (share > 0) d.push_back({{"row", row}, {"stage", st}, {"share", share}, {"order", &st - &stages[0]}});
      }
      tab.rows.back().push_back(num_cell(100 * kept / frames));
      tab.rows.back().push_back(num_cell(100 * (lost.count(kSizeAlone) ? lost[kSizeAlone] : 0) / frames));
    }
    if (!tab.rows.empty()) {
      out << "<h2>Where the target was lost first (diagnosis.csv; share of its visible frames)</h2>\n" << tab.html();
      if (!d.empty())  // never lost anywhere: the table says so, there is nothing to plot
        pg.plot("diagnosis", {{"data", {{"values", d}}},
                            {"width", 640},
                            {"height", {{"step", 18}}},
                            {"mark", {{"type", "bar"}, {"tooltip", true}}},
                            {"encoding",
                             {{"y", {{"field", "row"}, {"type", "nominal"}, {"title", nullptr}}},
                              {"x", {{"field", "share"}, {"type", "quantitative"}, {"stack", "zero"}, {"title", "% of visible frames lost first at"}}},
                              {"order", {{"field", "order"}}},
                              {"color", {{"field", "stage"}, {"type", "nominal"}, {"sort", stages}, {"title", "stage"}}}}}});
    }
  }
}

std::string page_html(const Page& pg, const fs::path& dir) {
  std::ostringstream h;
  const std::time_t now = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M", std::localtime(&now));
  json data = {{"kind", pg.kind}, {"plots", pg.plots}, {"has_plots", report_has_plots()}};
  std::string blob = data.dump();
  for (size_t p = 0; (p = blob.find("</", p)) != std::string::npos; p += 3) blob.replace(p, 2, "<\\/");
  auto script = [&](const char* b, const char* e) {
    std::string s(b, e);
    for (size_t p = 0; (p = s.find("</script", p)) != std::string::npos;) s.replace(p, 8, "<\\/script");
    h << "<script>" << s << "</script>\n";
  };
  h << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << esc(pg.title) << "</title>\n<style>\n"
    << "body{font:14px/1.4 system-ui,sans-serif;margin:1.5em auto;max-width:1100px;padding:0 1em;color:#222}\n"
    << "table{border-collapse:collapse;margin:.5em 0 1.2em}th,td{border:1px solid #ccc;padding:3px 8px;text-align:right}\n"
    << "th:first-child,td:first-child{text-align:left}thead th{background:#f3f3f3;cursor:pointer}\n"
    << "td.best{font-weight:bold}tr.study td{color:#666;font-style:italic}tr.failed td{background:#fdd}\n"
    << ".failures{border:2px solid #d62728;padding:0 1em;margin:1em 0}pre{background:#f6f6f6;padding:.5em;overflow:auto}\n"
    << ".warn{color:#b35900}.thumbs{display:flex;flex-wrap:wrap;gap:8px}figure{margin:0}figcaption{font-size:12px}\n"
    << ".plot{margin:.5em 0 1em}.plot-error{color:#d62728}h2{margin-top:1.6em;border-bottom:1px solid #ddd}\n"
    << "</style></head>\n<body>\n<h1>" << esc(pg.title) << "</h1>\n<p>" << esc(fs::absolute(dir).lexically_normal().string())
    << " — written " << when << " by skygraph report" << (report_has_plots() ? "" : " (built without vega: tables only)")
    << "</p>\n"
    << pg.body.str() << "<script type=\"application/json\" id=\"report-data\">" << blob << "</script>\n";
#if SKYGRAPH_REPORT_PLOTS
  script(skygraph_vega_js_begin, skygraph_vega_js_end);
  script(skygraph_vega_lite_js_begin, skygraph_vega_lite_js_end);
  script(skygraph_vega_embed_js_begin, skygraph_vega_embed_js_end);
#endif
  script(skygraph_report_js_begin, skygraph_report_js_end);
  h << "</body></html>\n";
  return h.str();
}

}  // namespace

fs::path write_report(const fs::path& dir, const fs::path& out) {
  if (!fs::is_directory(dir)) throw Error(dir.string() + ": not a folder");
  Page pg;
  if (fs::exists(dir / "sequences.csv")) {
    pg.title = "skygraph comparison: " + fs::absolute(dir).lexically_normal().filename().string();
    compare_page(dir, pg);
  } else {
    pg.title = "skygraph run: " + fs::absolute(dir).lexically_normal().filename().string();
    run_page(dir, pg);
  }
  const fs::path file = out.empty() ? dir / "report.html" : out;
  OutputFile o(file);
  o << page_html(pg, dir);
  o.close();
  return file;
}

int report(const std::string& dir, const std::string& out) {
  try {
    const fs::path f = write_report(dir, out);
    std::cerr << "report: " << f.string() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace skygraph::cli
