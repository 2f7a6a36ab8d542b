// skygraph report on folders written here: what the page says and plots, read back from it.
#include "cli/report.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <skygraph/node.hpp>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

fs::path fresh(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("skygraph_report_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& f, const std::string& text) {
  fs::create_directories(f.parent_path());
  std::ofstream(f) << text;
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The page's plot specs, as the page's script reads them.
json page_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"report-data\">";
  const size_t a = html.find(open);
  EXPECT_NE(a, std::string::npos);
  const size_t b = html.find("</script>", a);
  return json::parse(html.substr(a + open.size(), b - a - open.size()));
}

const json* plot(const json& data, const std::string& id) {
  for (const auto& p : data["plots"])
    if (p["id"] == id) return &p["spec"];
  return nullptr;
}

}  // namespace

// A long run: each series is cut down to a page that opens at once, but a one-frame spike stays.
TEST(Report, ALongRunIsDownsampledAndKeepsItsOneFrameSpike) {
  const fs::path d = fresh("long");
  std::ostringstream t, g;
  t << "frame,present,head_x,head_y,head_r,body_cx,body_cy,body_w,body_h,body_angle_deg,direction_deg\n";
  g << "frame,person_id,is_target,visible,head_x,head_y,head_r,body_cx,body_cy,body_w,body_h,body_angle_deg,direction_deg,moving\n";
  for (int f = 0; f < 20000; ++f) {
    const double off = f == 12345 ? 300 : 2;
    t << f << ",1," << 100 + off << ",200,20,100,200,80,40,0,0\n";
    g << f << ",1,1,1,100,200,20,100,200,80,40,0,0,1\n";
  }
  write(d / "targets.csv", t.str());
  write(d / "truth.csv", g.str());
  const fs::path page = skygraph::cli::write_report(d);
  EXPECT_EQ(page, d / "report.html");
  const std::string html = slurp(page);
  const json data = page_data(html);
  const json* err = plot(data, "error_px");
  ASSERT_NE(err, nullptr);
  const json& rows = (*err)["data"]["values"];
  EXPECT_LE(rows.size(), 1500u);
  EXPECT_GT(rows.size(), 500u);
  double top = 0;
  for (const auto& r : rows) top = std::max(top, r["y"].get<double>());
  EXPECT_DOUBLE_EQ(top, 300);
  // The one frame off the head is the one lost stretch (no diagnosis.csv: the head criterion).
  EXPECT_NE(html.find("1 stretch with the target visible and not tracked"), std::string::npos);
  EXPECT_NE(html.find("In the picture, pixels"), std::string::npos);  // no drone pose: image coordinates
}

// The trajectory is on the ground when drone_truth.csv has the camera's view: a head seen at the
// picture's centre is where the view says the optical axis meets the floor.
TEST(Report, TheTrajectoryIsInGroundMetresThroughTheView) {
  const fs::path d = fresh("ground");
  write(d / "targets.csv",
        "frame,present,head_x,head_y,head_r,body_cx,body_cy,body_w,body_h,body_angle_deg,direction_deg\n0,1,320,240,20,320,240,80,40,0,0\n");
  write(d / "truth.csv", "frame,person_id,is_target,visible,head_x,head_y,head_r,body_cx,body_cy,body_w,body_h,body_angle_deg,"
                         "direction_deg,moving\n0,1,1,1,320,240,20,320,240,80,40,0,0,0\n");
  // 220 px per metre, image up = +x (yaw 0), the axis on (2, 1): u = 320 - 220 (y - 1), v = 240 - 220 (x - 2).
  write(d / "drone_truth.csv", "frame,time_s,x_m,y_m,z_m,yaw_deg,u_x,u_y,u_0,v_x,v_y,v_0\n0,0,2,1,3,0,0,-220,540,-220,0,680\n");
  const json data = page_data(slurp(skygraph::cli::write_report(d)));
  const json* tr = plot(data, "trajectory");
  ASSERT_NE(tr, nullptr);
  bool seen = false;
  for (const auto& r : (*tr)["data"]["values"])
    if (r["s"] == "tracked") {
      EXPECT_NEAR(r["x"].get<double>(), 2, 1e-9);
      EXPECT_NEAR(r["y"].get<double>(), 1, 1e-9);
      seen = true;
    }
  EXPECT_TRUE(seen);
}

// A comparison: a failed cell is named with its log, its row is not ranked, the best of the
// others is bold; one / several people come from truth.csv, the altitude from drone_truth.csv.
TEST(Report, AComparisonNamesTheFailureAndRanksOnlyCompleteRows) {
  const fs::path d = fresh("cmp");
  write(d / "sequences.csv",
        "graph,sequence,ground,exit,frames,head_sr,tracking_sr,direction_sr,ms_p50,ms_p95,run_dir\n"
        "alpha,walk,simple,0,100,0.9,0.8,0.7,2,3,runs/alpha/walk\n"
        "beta,walk,simple,1,0,0,0,0,0,0,runs/beta/walk\n"
        "gamma,walk,simple,0,100,0.95,0.6,0.9,1,2,runs/gamma/walk\n");
  for (const char* g : {"alpha", "gamma"}) {
    write(d / "runs" / g / "walk" / "truth.csv",
          "frame,person_id,is_target,visible,head_x,head_y,head_r,body_cx,body_cy,body_w,body_h,body_angle_deg,direction_deg,moving\n"
          "0,1,1,1,1,1,1,1,1,1,1,0,0,0\n0,2,0,1,1,1,1,1,1,1,1,0,0,0\n");
    write(d / "runs" / g / "walk" / "drone_truth.csv", "frame,time_s,x_m,y_m,z_m,yaw_deg\n0,0,0,0,3.9,0\n1,0,0,0,4.1,0\n2,0,0,0,4.0,0\n");
    // A closed loop: a flight log and the episode's verdict (alpha kept the walker, gamma did not).
    write(d / "runs" / g / "walk" / "flight.csv", "frame,time_s,state,action,roll,pitch,gaz,yaw,flying,altitude_m\n0,0,follow,none,0,0,0,0,1,4\n");
    write(d / "runs" / g / "walk" / "metrics.json",
          std::string("{\"frames\": 100, \"episode_success\": ") + (g == std::string("alpha") ? "true" : "false") + "}\n");
  }
  write(d / "runs/beta/walk/log.txt", "starting\nerror: node 'camera' failed in open: cannot open video 'x.avi'\n");
  const std::string html = slurp(skygraph::cli::write_report(d));
  EXPECT_NE(html.find("Failed runs (1)"), std::string::npos);
  EXPECT_NE(html.find("error: node 'camera' failed in open: cannot open video 'x.avi'"), std::string::npos);  // its log's end
  EXPECT_NE(html.find("simple, several"), std::string::npos);  // two people in the truth
  EXPECT_NE(html.find("simple, 4.0 m"), std::string::npos);    // the median altitude, to 0.5 m
  // Tracking: alpha 80.0 beats gamma 60.0 and is bold; beta (failed) is never bold.
  EXPECT_NE(html.find("<td data-v=\"80.000000\" class=\"best\">80.0</td>"), std::string::npos);
  EXPECT_EQ(html.find("<td data-v=\"60.000000\" class=\"best\">"), std::string::npos);
  EXPECT_NE(html.find("Closed-loop episodes"), std::string::npos);
  EXPECT_NE(html.find("<td data-v=\"100.000000\" class=\"best\">100 % (1/1)</td>"), std::string::npos);  // alpha
  EXPECT_NE(html.find("<td data-v=\"0.000000\">0 % (0/1)</td>"), std::string::npos);                       // gamma
  EXPECT_NE(html.find("80 % (40/50)"), std::string::npos);  // the study's, beside
  const json data = page_data(html);
  const json* bars = plot(data, "per_sequence");
  ASSERT_NE(bars, nullptr);
  int failed = 0;
  for (const auto& r : (*bars)["data"]["values"]) failed += r["what"] == "failed run";
  EXPECT_EQ(failed, 1);
}

// diagnosis.csv as eval.truth writes it now (body_scale, size_alone after lost_at) and as it did
// before: the same stages, and the body_box frames its size alone lost counted apart.
TEST(Report, TheDiagnosisStagesEndAtLostAtAndTheSizeAloneIsCounted) {
  const fs::path d = fresh("diagnosis");
  write(d / "new.csv",
        "frame,head,body_box,lost_at,body_scale,size_alone\n"
        "0,1,1,,1.000,0\n1,1,0,body_box,1.420,1\n2,1,0,body_box,1.010,0\n3,0,,head,,\n");
  write(d / "old.csv", "frame,head,body_box,lost_at\n0,1,1,\n1,1,0,body_box\n");
  double frames = 0;
  std::vector<std::string> stages;
  double scale = 0;
  const auto lost = skygraph::cli::read_diagnosis(d / "new.csv", frames, stages, &scale);
  EXPECT_EQ(frames, 4);
  EXPECT_DOUBLE_EQ(scale, 1.01);  // the median of 1.000, 1.420, 1.010
  EXPECT_EQ(stages, (std::vector<std::string>{"head", "body_box"}));
  EXPECT_EQ(lost.at("body_box"), 2);
  EXPECT_EQ(lost.at("head"), 1);
  EXPECT_EQ(lost.at(skygraph::cli::kSizeAlone), 1);
  stages.clear();
  const auto before = skygraph::cli::read_diagnosis(d / "old.csv", frames, stages, &scale);
  EXPECT_TRUE(std::isnan(scale));
  EXPECT_EQ(stages, (std::vector<std::string>{"head", "body_box"}));
  EXPECT_EQ(before.at("body_box"), 1);
  EXPECT_EQ(before.count(skygraph::cli::kSizeAlone), 0u);
}

TEST(Report, AFolderOfNeitherKindIsRefusedByName) {
  const fs::path d = fresh("empty");
  try {
    skygraph::cli::write_report(d);
    FAIL() << "no error";
  } catch (const skygraph::Error& e) {
    EXPECT_NE(std::string(e.what()).find(d.string() + ": no targets.csv"), std::string::npos) << e.what();
  }
  EXPECT_THROW(skygraph::cli::write_report(d / "missing"), skygraph::Error);
  write(d / "sequences.csv", "graph,sequence\n");
  try {
    skygraph::cli::write_report(d);
    FAIL() << "no error";
  } catch (const skygraph::Error& e) {
    EXPECT_NE(std::string(e.what()).find("sequences.csv:1: missing column 'ground'"), std::string::npos) << e.what();
  }
}
