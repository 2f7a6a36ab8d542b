#include <gtest/gtest.h>

#include <skygraph/harness.hpp>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

#include <thread>

#include "io_nodes.hpp"
#include "recording.hpp"

namespace skygraph::io {
namespace {

namespace fs = std::filesystem;

fs::path temp(const std::string& n) { return scratch_dir("io_" + n); }

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// Writes `n` frames to DIR/v.avi through io.video_writer; `texture` adds noise so frames
// are not all tiny.
void write_video(const fs::path& d, int n, bool texture) {
  RunInfo run;
  run.out_dir = d;
  Harness<VideoWriter> w("{ file: v.avi }", run);
  for (int i = 0; i < n; ++i) {
    cv::Mat img(120, 160, CV_8UC3, cv::Scalar(i * 20 % 256, 100, 200 - i * 10 % 200));
    if (texture) cv::randu(img(cv::Rect(0, 0, 80, 60)), 0, 255);
    w.push(VideoWriter::kFrame, Frame{img, i}).tick();
  }
}

TEST(Video, WriteThenReadBackEveryFrame) {
  const auto d = temp("rw");
  write_video(d, 12, false);
  Harness<VideoSource> r("{ path: " + (d / "v.avi").string() + " }");
  int n = 0;
  while (!r.ended()) {
    r.tick();
    if (const Frame* f = r.last(VideoSource::kFrame)) {
      EXPECT_EQ(f->index, n);
      EXPECT_EQ(f->image.size(), cv::Size(160, 120));
      EXPECT_NEAR(f->image.at<cv::Vec3b>(60, 80)[0], n * 20, 12);  // MJPG is lossy but close
      ++n;
    }
  }
  EXPECT_EQ(n, 12);
}

TEST(Video, ImageFolderInNameOrderSkippingDamagedFiles) {
  const auto d = temp("folder");
  for (int i = 0; i < 3; ++i) cv::imwrite((d / ("f" + std::to_string(i) + ".png")).string(), cv::Mat(8, 8, CV_8UC3, cv::Scalar(i)));
  std::ofstream(d / "f1b.png") << "not a png";  // between f1 and f2
  std::ofstream(d / "f1c.png");                  // zero bytes: a frame of no size
  Harness<VideoSource> r("{ path: " + d.string() + " }");
  std::vector<int> seen;
  for (int i = 0; i < 6 && !r.ended(); ++i) {
    r.tick();
    if (const Frame* f = r.last(VideoSource::kFrame)) seen.push_back(f->image.at<cv::Vec3b>(0, 0)[0]);
  }
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2}));
}

TEST(Video, BadInputsNameTheFile) {
  const auto d = temp("bad");
  EXPECT_NE(error_of([&] { Harness<VideoSource>("{ path: " + (d / "nope.avi").string() + " }").tick(); })
                .find("nope.avi' does not exist"),
            std::string::npos);
  EXPECT_NE(error_of([&] { Harness<VideoSource>("{ path: " + d.string() + " }").tick(); }).find("has no images"),
            std::string::npos);
  std::ofstream(d / "junk.avi") << "garbage";
  EXPECT_NE(error_of([&] { Harness<VideoSource>("{ path: " + (d / "junk.avi").string() + " }").tick(); })
                .find("cannot open video"),
            std::string::npos);
}

// A video cut short (a copy that stopped, a full disk while recording): every frame that is
// there is read, then the stream ends with a warning that names the file and the count.
TEST(Video, TruncatedFileGivesTheFramesItHasAndSaysSo) {
  const auto d = temp("trunc");
  write_video(d, 40, true);
  const auto size = fs::file_size(d / "v.avi");
  fs::resize_file(d / "v.avi", size / 2);
  testing::internal::CaptureStderr();
  int frames = 0;
  {
    Harness<VideoSource> r("{ path: " + (d / "v.avi").string() + " }");
    for (int i = 0; i < 60 && !r.ended(); ++i) r.tick();
    frames = int(r.emitted(VideoSource::kFrame).size());
  }
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_GT(frames, 10);
  EXPECT_LT(frames, 40);
  EXPECT_NE(err.find("v.avi: the stream ended after " + std::to_string(frames) + " of 40 frames (file truncated?)"),
            std::string::npos)
      << err;
}

// ---- CSV as any CSV reader writes it -----------------------------------------------

TEST(Csv, CrlfBomQuotesAndBlankLines) {
  const CsvFile t = parse_csv("\xEF\xBB\xBF" "frame,name,x\r\n1,\"a, \"\"quoted\"\" one\",2.5\r\n2,\"two\r\nlines\",-1\r\n\r\n  \r\n", "t.csv");
  ASSERT_EQ(t.header, (std::vector<std::string>{"frame", "name", "x"}));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0].fields[1], "a, \"quoted\" one");
  EXPECT_EQ(t.rows[1].fields[1], "two\r\nlines");
  EXPECT_EQ(t.number(t.rows[0], t.require("x")), 2.5);
  EXPECT_EQ(t.rows[1].line, 3);
  EXPECT_EQ(t.number_or(parse_csv("a,b\n1,\n", "e.csv").rows[0], 1, -7), -7);
}

TEST(Csv, ErrorsNameFileLineAndColumn) {
  EXPECT_EQ(error_of([] { parse_csv("a,b\n1,2\n3\n", "t.csv"); }), "t.csv:3: 1 fields, header has 2");
  EXPECT_EQ(error_of([] { parse_csv("a,b\n1,2,3\n", "t.csv"); }), "t.csv:2: 3 fields, more than the header's 2");
  EXPECT_EQ(error_of([] { parse_csv("a,b\n1,\"open\n", "t.csv"); }), "t.csv:2: a quoted field is not closed");
  EXPECT_EQ(error_of([] { parse_csv("", "t.csv"); }), "t.csv:1: empty file, expected a header");
  const CsvFile t = parse_csv("a,b\r\n1,x2\r\n", "t.csv");
  EXPECT_EQ(error_of([&] { t.number(t.rows[0], t.require("b")); }), "t.csv:2: column 'b': 'x2' is not a number");
  EXPECT_EQ(error_of([&] { t.require("c"); }), "t.csv:1: missing column 'c'");
}

// A recording whose truth.csv came from Python's csv module (CRLF), with a BOM and a blank
// line at the end, plays like one skygraph wrote; without drone_truth.csv and no altitude
// given, no drone state is invented.
TEST(Recording, ReadsTruthLikeAnyCsvReaderAndInventsNoAltitude) {
  const auto d = temp("rec_crlf");
  write_video(d, 3, false);
  fs::rename(d / "v.avi", d / "video.avi");
  {
    std::ofstream t(d / "truth.csv", std::ios::binary);
    t << "\xEF\xBB\xBF" "frame,person_id,is_target,visible,head_x,head_y,head_r,body_cx,body_cy,body_w,body_h,body_angle_deg,direction_deg,moving\r\n"
         "0,1,1,1,10,20,5,12,22,30,15,0,90,1\r\n"
         "1,1,1,1,\"11\",20,5,12,22,30,15,0,90,1\r\n\r\n";
  }
  RunInfo run;
  run.graph_dirs = {d};
  Harness<RecordingSource> r("{ path: " + d.string() + " }", run);
  r.tick();
  ASSERT_NE(r.last(RecordingSource::kTruth), nullptr);
  ASSERT_EQ(r.last(RecordingSource::kTruth)->people.size(), 1u);
  EXPECT_EQ(r.last(RecordingSource::kTruth)->people[0].head.center, cv::Point2f(10, 20));
  EXPECT_EQ(r.last(RecordingSource::kState), nullptr);
  r.tick();
  EXPECT_EQ(r.last(RecordingSource::kTruth)->people[0].head.center, cv::Point2f(11, 20));
  // With a known flight height, that is what the state says.
  Harness<RecordingSource> given("{ path: " + d.string() + ", altitude: 4 }", run);
  given.tick();
  ASSERT_NE(given.last(RecordingSource::kState), nullptr);
  EXPECT_EQ(given.last(RecordingSource::kState)->altitude_m, 4);
}

// In a control thread there is no frame: the rows carry the time they were logged.
TEST(FlightCsv, RealTimesWithoutFrames) {
  const auto d = temp("flight");
  RunInfo run;
  run.out_dir = d;
  {
    Harness<FlightCsv> h("", run);
    h.push(FlightCsv::kCommand, Command{}).tick();
    std::this_thread::sleep_for(std::chrono::milliseconds(60));
    h.push(FlightCsv::kCommand, Command{}).tick();
  }
  const CsvFile t = read_csv(d / "flight.csv");
  ASSERT_EQ(t.rows.size(), 2u);
  const int c = t.require("time_s");
  EXPECT_GE(t.number(t.rows[1], c) - t.number(t.rows[0], c), 0.05);
}

TEST(TruthCsv, DesignColumns) {
  const auto d = temp("truth");
  RunInfo run;
  run.out_dir = d;
  {
    Harness<TruthCsv> h("", run);
    GroundTruth gt;
    gt.frame = 4;
    gt.drone_z_m = 3;
    PersonTruth p{2, true, true, true, Circle{{100, 50}, 20, 1}, cv::RotatedRect({100, 60}, {90, 50}, -30), 45};
    gt.people.push_back(p);
    h.push(TruthCsv::kTruth, gt).tick();
  }
  std::ifstream in(d / "truth.csv");
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(header, "frame,person_id,is_target,visible,head_x,head_y,head_r,body_cx,body_cy,body_w,body_h,body_angle_deg,"
                    "direction_deg,moving");
  EXPECT_EQ(row, "4,2,1,1,100.00,50.00,20.00,100.00,60.00,90.00,50.00,30.00,45.00,1");
  std::ifstream dr(d / "drone_truth.csv");
  std::getline(dr, header);
  std::getline(dr, row);
  EXPECT_EQ(header, "frame,time_s,x_m,y_m,z_m,yaw_deg,u_x,u_y,u_0,v_x,v_y,v_0");
  EXPECT_EQ(row, "4,0.0000,0.0000,0.0000,3.0000,0.00,,,,,,");  // no view known: its six fields empty
}

TEST(TargetsAndMotCsv, DesignColumnsAndMotRows) {
  const auto d = temp("targets");
  RunInfo run;
  run.out_dir = d;
  {
    Harness<TargetsCsv> tc("", run);
    Harness<MotCsv> mot("", run);
    Target t;
    t.present = true;
    t.head = Circle{{110, 50}, 20, 1};
    t.body = cv::RotatedRect({100, 60}, {50, 90}, 0);  // long side vertical: shoulder line at 90 deg
    t.direction_deg = 0;
    tc.push(TargetsCsv::kFrame, Frame{cv::Mat(), 0}).push(TargetsCsv::kTarget, t).tick();
    tc.push(TargetsCsv::kFrame, Frame{cv::Mat(), 1}).tick();  // no target: an empty row
    mot.push(MotCsv::kFrame, Frame{cv::Mat(), 0}).push(MotCsv::kTarget, t).tick();
    mot.push(MotCsv::kFrame, Frame{cv::Mat(), 1}).tick();
  }
  std::ifstream in(d / "targets.csv");
  std::string header, r0, r1;
  std::getline(in, header);
  std::getline(in, r0);
  std::getline(in, r1);
  EXPECT_EQ(header, "frame,present,head_x,head_y,head_r,body_cx,body_cy,body_w,body_h,body_angle_deg,direction_deg");
  EXPECT_EQ(r0, "0,1,110.00,50.00,20.00,100.00,60.00,90.00,50.00,90.00,0.00");
  EXPECT_EQ(r1, "1,0,,,,,,,,,");
  std::ifstream m(d / "tracks.txt");
  std::string row, none;
  std::getline(m, row);
  EXPECT_EQ(row, "1,1,75.00,15.00,50.00,90.00,1,-1,-1,-1");
  EXPECT_FALSE(std::getline(m, none));
}

}  // namespace
}  // namespace skygraph::io
