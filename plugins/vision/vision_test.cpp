// The study's vision steps, each on a case whose answer is known.
#include <gtest/gtest.h>

#include <optional>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <fstream>
#include <limits>
#include <random>

#include <skygraph/harness.hpp>

#include <filesystem>

#include "acm_clothes.hpp"
#include "cap_model.hpp"
#include "colour.hpp"
#include "direction.hpp"
#include "existence.hpp"
#include "hough_head.hpp"
#include "meanshift.hpp"
#include "particular_person.hpp"
#include "pf_redetect.hpp"
#include "snake.hpp"

namespace skygraph::vision {
namespace {

const cv::Scalar kFloor(178, 118, 52), kShirt(50, 60, 200), kHair(24, 22, 26);

// A person from above on a plain floor: shirt ellipse, dark head slightly ahead.
cv::Point2f ahead(double heading_deg, float px) {
  const double a = heading_deg * CV_PI / 180;
  return {float(std::cos(a)) * px, -float(std::sin(a)) * px};
}
void draw_person(cv::Mat& img, cv::Point2f body, double heading_deg) {
  // Shoulder line perpendicular to the heading: ellipse long axis across it.
  cv::ellipse(img, body, cv::Size(55, 26), -heading_deg + 90, 0, 360, kShirt, cv::FILLED, cv::LINE_AA);
  cv::circle(img, body + ahead(heading_deg, 11), 22, kHair, cv::FILLED, cv::LINE_AA);
}
cv::Mat person(cv::Point2f body, double heading_deg, cv::Size size = {640, 480}) {
  cv::Mat img(size, CV_8UC3, kFloor);
  draw_person(img, body, heading_deg);
  return img;
}

TEST(Snake, ConvergesOntoAKnownEllipse) {
  cv::Mat like = cv::Mat::zeros(300, 300, CV_8U);
  cv::ellipse(like, cv::Point(150, 150), cv::Size(80, 50), 20, 0, 360, 255, cv::FILLED);
  const cv::Mat mag = edge_strength(like);
  auto c = greedy_snake(mag, ellipse_points({150, 150}, 120, 120, 0, 60), SnakeParams{});
  // Every point ends on the ellipse's outline: |(x/a)^2 + (y/b)^2 - 1| small in the ellipse frame.
  const double t = 20 * CV_PI / 180;
  double worst = 0;
  for (auto& p : c) {
    const double x = (p.x - 150) * std::cos(t) + (p.y - 150) * std::sin(t);
    const double y = -(p.x - 150) * std::sin(t) + (p.y - 150) * std::cos(t);
    const double r = std::sqrt(x * x / (80.0 * 80) + y * y / (50.0 * 50));
    worst = std::max(worst, std::abs(r - 1));
  }
  EXPECT_LT(worst, 0.08) << "a point stayed more than 8 % off the outline";
}

TEST(HoughHead, FindsTheDarkHeadAndIgnoresABrightCircle) {
  cv::Mat img = person({300, 240}, 0);
  cv::circle(img, cv::Point(500, 100), 22, cv::Scalar(230, 230, 230), cv::FILLED, cv::LINE_AA);  // a white ball
  for (const char* method : {"gradient", "gradient_alt"}) {
    Harness<HoughHeadDetector> h(std::string("{ altitude: 3.0, model: black, method: ") + method + " }");
    h.push(HoughHeadDetector::kFrame, Frame{img}).tick();
    const Circles* c = h.last(HoughHeadDetector::kHeads);
    ASSERT_NE(c, nullptr);
    ASSERT_FALSE(c->items.empty()) << method;
    EXPECT_LT(cv::norm(c->items[0].center - cv::Point2f(311, 240)), 3) << method;
    for (const auto& x : c->items)
      EXPECT_GT(cv::norm(x.center - cv::Point2f(500, 100)), 10) << method << ": the white ball scored as a head";
  }
}

TEST(HoughHead, RadiusRangeFollowsAltitude) {
  EXPECT_NEAR(head_radius_px(0.105, 3.0, 640), 23.1, 0.1);
  EXPECT_NEAR(head_radius_px(0.105, 4.0, 640), 17.3, 0.1);
  cv::Mat img = person({300, 240}, 0);
  Harness<HoughHeadDetector> high("{ altitude: 8.0, model: black }");  // expects ~8 px heads: a 22 px one is out of range
  high.push(HoughHeadDetector::kFrame, Frame{img}).tick();
  for (const auto& x : high.last(HoughHeadDetector::kHeads)->items) EXPECT_LT(x.radius, 12);
}

// altitude auto and model auto (the defaults): no flight height, no hair colour known. Heads
// of every colour on a shirt are found at any size from 1.5 m to 8 m.
TEST(HoughHead, AutoFindsHeadsOfAnyColourAtAnySize) {
  const std::vector<cv::Scalar> hair = {kHair, {30, 52, 85}, {95, 165, 205}, {150, 150, 155}, {135, 165, 215}};
  for (float scale : {0.55f, 1.0f, 1.8f}) {  // heads of 12, 22 and 40 px: about 5.5, 3 and 1.7 m
    for (const auto& h : hair) {
      cv::Mat img(480, 640, CV_8UC3, kFloor);
      const cv::Point2f body(300, 240), head = body + ahead(0, 11 * scale);
      cv::ellipse(img, body, cv::Size(cvRound(55 * scale), cvRound(26 * scale)), 90, 0, 360, kShirt, cv::FILLED, cv::LINE_AA);
      cv::circle(img, head, cvRound(22 * scale), h, cv::FILLED, cv::LINE_AA);
      Harness<HoughHeadDetector> hd;
      hd.push(HoughHeadDetector::kFrame, Frame{img}).tick();
      const Circles* c = hd.last(HoughHeadDetector::kHeads);
      ASSERT_NE(c, nullptr);
      const bool found = std::any_of(c->items.begin(), c->items.end(), [&](const Circle& x) {
        return cv::norm(x.center - head) < 0.25 * 22 * scale && std::abs(x.radius - 22 * scale) < 0.3 * 22 * scale;
      });
      EXPECT_TRUE(found) << "hair " << h << " at scale " << scale;
    }
  }
}

// A head as bright as the shirt under it (blond on yellow): grey has no edge there, its colour
// does. With edges: lab it is found and scores as a head; the shirt's shoulders beside it,
// alike the rest of the shirt on one side, score below it.
TEST(HoughHead, AHeadAsBrightAsTheShirtIsFoundByItsColour) {
  const cv::Scalar shirt(40, 205, 170), blond(95, 165, 215);  // BGR: yellow-green and blond, grey 174 / 171
  cv::Mat img(480, 640, CV_8UC3, kFloor);
  cv::ellipse(img, {300, 240}, cv::Size(42, 62), 0, 0, 360, shirt, cv::FILLED, cv::LINE_AA);  // the head inside it
  const cv::Point2f head(311, 240);
  cv::circle(img, head, 22, blond, cv::FILLED, cv::LINE_AA);
  auto best_on_head = [&](const std::string& edges) {
    Harness<HoughHeadDetector> hd("{ altitude: 3.0, edges: " + edges + " }");
    hd.push(HoughHeadDetector::kFrame, Frame{img}).tick();
    const Circles* c = hd.last(HoughHeadDetector::kHeads);
    return c && !c->items.empty() && cv::norm(c->items[0].center - head) < 0.25 * 22;
  };
  EXPECT_TRUE(best_on_head("lab"));
  EXPECT_FALSE(best_on_head("grey")) << "grey found it: the case does not test colour edges";
  // Tracking it (scale locked on it, one plane searched a frame): the detector settles on a
  // plane that sees this head and keeps finding it.
  Harness<HoughHeadDetector> hd("{ altitude: auto }");
  Target t;
  t.present = true;
  t.head = Circle{head, 22, 1};
  int found = 0;
  for (int i = 0; i < 12; ++i) {
    hd.push(HoughHeadDetector::kFrame, Frame{img}).push(HoughHeadDetector::kTarget, t).tick();
    const Circles* c = hd.last(HoughHeadDetector::kHeads);
    found += i >= 4 && c && std::any_of(c->items.begin(), c->items.end(), [&](const Circle& x) { return cv::norm(x.center - head) < 0.25 * 22; });
  }
  EXPECT_EQ(found, 8) << "frames 4-11 with the head among the candidates";
}

// lost_planes: turn spreads the search for anyone over frames, one plane each: the same head that
// only a colour plane sees is still found within every three frames, and not on the frames the
// grey plane has (so each of those frames really did a third of the work).
TEST(HoughHead, SearchingAnyoneThePlanesCanTakeTurns) {
  const cv::Scalar shirt(40, 205, 170), blond(95, 165, 215);
  cv::Mat img(480, 640, CV_8UC3, kFloor);
  cv::ellipse(img, {300, 240}, cv::Size(42, 62), 0, 0, 360, shirt, cv::FILLED, cv::LINE_AA);
  const cv::Point2f head(311, 240);
  cv::circle(img, head, 22, blond, cv::FILLED, cv::LINE_AA);
  auto found_on = [&](const std::string& planes) {
    Harness<HoughHeadDetector> hd("{ lost_planes: " + planes + " }");
    std::vector<bool> on;
    for (int i = 0; i < 9; ++i) {
      hd.push(HoughHeadDetector::kFrame, Frame{img}).tick();
      const Circles* c = hd.last(HoughHeadDetector::kHeads);
      on.push_back(c && std::any_of(c->items.begin(), c->items.end(), [&](const Circle& x) { return cv::norm(x.center - head) < 0.25 * 22; }));
    }
    return on;
  };
  const std::vector<bool> all = found_on("all"), turn = found_on("turn");
  EXPECT_EQ(std::count(all.begin(), all.end(), true), 9);
  for (int i = 0; i + 3 <= 9; ++i) EXPECT_TRUE(turn[size_t(i)] || turn[size_t(i + 1)] || turn[size_t(i + 2)]) << "frames " << i << "-" << i + 2;
  EXPECT_LE(std::count(turn.begin(), turn.end(), true), 6) << "found on the grey plane's frames too: every plane searched";
  EXPECT_FALSE(turn[0]) << "frame 0 searches grey, which has no edge at this head";
}

// Once the target is confirmed (the final target @-1, with its head), the range locks on its
// head: a circle twice its size is no longer a candidate; the learned colour ranks its head first.
TEST(HoughHead, AutoLocksTheScaleOnTheConfirmedHead) {
  cv::Mat img = person({300, 240}, 0);
  cv::circle(img, cv::Point(520, 120), 45, cv::Scalar(30, 30, 30), cv::FILLED, cv::LINE_AA);  // a large dark disc
  Harness<HoughHeadDetector> hd;
  auto big = [&] {
    const Circles* c = hd.last(HoughHeadDetector::kHeads);
    return std::any_of(c->items.begin(), c->items.end(), [](const Circle& x) { return cv::norm(x.center - cv::Point2f(520, 120)) < 8; });
  };
  hd.push(HoughHeadDetector::kFrame, Frame{img}).tick();
  EXPECT_TRUE(big()) << "searching: every size is a candidate";
  Target t;
  t.present = true;
  t.head = Circle{{311, 240}, 22, 1};
  for (int i = 0; i < 3; ++i) hd.push(HoughHeadDetector::kFrame, Frame{img}).push(HoughHeadDetector::kTarget, t).tick();
  EXPECT_FALSE(big()) << "locked on a 22 px head";
  const Circles* c = hd.last(HoughHeadDetector::kHeads);
  ASSERT_FALSE(c->items.empty());
  EXPECT_LT(cv::norm(c->items[0].center - cv::Point2f(311, 240)), 3);
  for (const auto& x : c->items) EXPECT_NEAR(x.radius, 22, 22 * 0.26);
}

// The target's head colour is learned from a circle found on its head, not from wherever the
// final target's head was put (a tracker's guess beside it: tune outdoors_4m_several_r5 learned
// lightness 75 for black hair, 24, and refused the target's own head from then on).
TEST(HoughHead, TheHeadColourIsLearnedOnlyFromACircleOnTheTargetsHead) {
  cv::Mat img = person({300, 240}, 0);
  const cv::Point2f head(311, 240), grey(520, 360);
  cv::circle(img, cv::Point(grey), 22, cv::Scalar(150, 150, 155), cv::FILLED, cv::LINE_AA);  // grey hair elsewhere
  auto kept = [](const Circles* c, cv::Point2f at) {
    return c && std::any_of(c->items.begin(), c->items.end(), [&](const Circle& x) { return cv::norm(x.center - at) < 5; });
  };
  for (const std::string on : {"circle", "target"}) {
    // min_score 0.75: above what a round patch unlike a learned head can score (0.71).
    Harness<HoughHeadDetector> hd("{ min_score: 0.75, learn_on: " + on + " }");
    Target beside;
    beside.present = true;
    beside.head = Circle{{430, 330}, 22, 1};  // bare floor: no circle there
    for (int i = 0; i < 3; ++i) hd.push(HoughHeadDetector::kFrame, Frame{img}).push(HoughHeadDetector::kTarget, beside).tick();
    hd.push(HoughHeadDetector::kFrame, Frame{img}).tick();
    EXPECT_EQ(kept(hd.last(HoughHeadDetector::kHeads), head), on == "circle") << "learn_on " << on;
  }
  // On the head it is learned: the grey head is then no longer like the target's.
  Harness<HoughHeadDetector> hd("{ min_score: 0.75 }");
  hd.push(HoughHeadDetector::kFrame, Frame{img}).tick();
  EXPECT_TRUE(kept(hd.last(HoughHeadDetector::kHeads), grey)) << "nothing learned: any round patch unlike its surroundings";
  Target t;
  t.present = true;
  t.head = Circle{head, 22, 1};
  for (int i = 0; i < 3; ++i) hd.push(HoughHeadDetector::kFrame, Frame{img}).push(HoughHeadDetector::kTarget, t).tick();
  hd.push(HoughHeadDetector::kFrame, Frame{img}).tick();
  EXPECT_TRUE(kept(hd.last(HoughHeadDetector::kHeads), head));
  EXPECT_FALSE(kept(hd.last(HoughHeadDetector::kHeads), grey));
}

// lost_level_radius: the target lost (the whole picture searched, the scale still locked), its
// 22 px head is sought on the picture shrunk to a 10 px head: found where it walked to, at its size.
TEST(HoughHead, ALostLockedHeadIsFoundOnTheShrunkPicture) {
  for (const std::string level : {"0", "10"}) {
    Harness<HoughHeadDetector> hd("{ lost_level_radius: " + level + " }");
    const cv::Mat here = person({300, 240}, 0), there = person({470, 330}, 0);
    Target seen;
    seen.present = true;
    seen.head = Circle{{311, 240}, 22, 1};
    for (int i = 0; i < 3; ++i) hd.push(HoughHeadDetector::kFrame, Frame{here}).push(HoughHeadDetector::kTarget, seen).tick();
    Target lost;
    lost.missing = 5;
    for (int i = 0; i < 3; ++i) hd.push(HoughHeadDetector::kFrame, Frame{there}).push(HoughHeadDetector::kTarget, lost).tick();
    const Circles* c = hd.last(HoughHeadDetector::kHeads);
    ASSERT_TRUE(c && !c->items.empty()) << level;
    const auto on = std::find_if(c->items.begin(), c->items.end(), [](const Circle& x) { return cv::norm(x.center - cv::Point2f(481, 330)) < 0.25 * 22; });
    ASSERT_NE(on, c->items.end()) << "lost_level_radius " << level << ": the head where he walked";
    EXPECT_NEAR(on->radius, 22, 22 * 0.26) << level;
  }
}

// A person drawn into a picture whose pixels are `aspect` as high as wide (the AR.Drone 2's
// 4:3 camera stretched into 640x360 at 0.75): the same ground shapes, squashed vertically.
cv::Mat stretched_person(cv::Point2f body, double heading_deg, double aspect, cv::Size size = {640, 360}) {
  cv::Mat square(cv::Size(size.width, cvRound(size.height / aspect)), CV_8UC3, kFloor), img;
  draw_person(square, cv::Point2f(body.x, float(body.y / aspect)), heading_deg);
  cv::resize(square, img, size, 0, 0, cv::INTER_AREA);
  return img;
}

// A ground rectangle turning on a stretched picture: its image size changes, its ground size
// does not, and the walking direction across its shoulders bends with the stretch.
TEST(PixelAspect, AGroundRectangleKeepsItsSizeAsItTurns) {
  for (double angle = -90; angle <= 180; angle += 15) {
    const cv::Size2f img = image_size({76, 27}, angle, 0.75);
    const cv::Size2f back = square_size(cv::RotatedRect({}, img, float(angle)), 0.75);
    EXPECT_NEAR(back.width, 76, 1e-3) << angle;
    EXPECT_NEAR(back.height, 27, 1e-3) << angle;
    EXPECT_LE(img.width, 76.001f);
    EXPECT_GE(img.width, 76 * 0.75f - 0.001f);
    // The model's ground size, measured at one angle, shown at another.
    const cv::RotatedRect shown = with_model_size(cv::RotatedRect({}, {10, 4}, float(angle)), cv::RotatedRect({}, image_size({76, 27}, 30, 0.75), 30), 0.75);
    EXPECT_NEAR(shown.size.width, img.width, 1e-3) << angle;
    EXPECT_NEAR(shown.size.height, img.height, 1e-3) << angle;
  }
  EXPECT_NEAR(image_size({76, 27}, 0, 0.75).width, 76, 1e-4);
  EXPECT_NEAR(image_size({76, 27}, 90, 0.75).width, 57, 1e-4);
  EXPECT_NEAR(image_size({76, 27}, 90, 0.75).height, 27, 1e-4);
  // Square pixels: exactly what the study's geometry gives.
  EXPECT_EQ(image_size({76, 27}, 37, 1), cv::Size2f(76, 27));
  EXPECT_DOUBLE_EQ(image_direction_across(30, 1), 300);
  // A line at 30 deg in the stretched picture is at 37.6 deg on the ground; its normal at
  // -52.4 deg there is -44.3 deg in the picture.
  EXPECT_NEAR(image_direction_across(30, 0.75), 315.7, 0.05);
}

// measure_width's span across the shoulders is the ground's, whatever the stretch.
TEST(AcmClothes, TheShoulderSpanIsMeasuredOnTheGround) {
  auto span = [](double aspect, double angle) {
    cv::Mat square = cv::Mat::zeros(cvRound(400 / aspect), 400, CV_8U), mask;
    cv::ellipse(square, cv::RotatedRect({200, float(200 / aspect)}, {100, 40}, float(angle)), 255, cv::FILLED);
    cv::resize(square, mask, {400, 400}, 0, 0, cv::INTER_NEAREST);
    const cv::RotatedRect torso = moment_box(mask);
    return shoulder_span(mask, torso, aspect);
  };
  for (double angle : {0.0, 35.0, 90.0, 140.0}) {
    const double flat = span(1, angle);
    EXPECT_GT(flat, 80) << angle;
    EXPECT_LT(flat, 100) << angle;
    EXPECT_NEAR(span(0.75, angle), flat, 0.04 * flat) << angle;
  }
  EXPECT_LT(shoulder_span(cv::Mat::zeros(50, 50, CV_8U), cv::RotatedRect({25, 25}, {10, 5}, 0)), 0) << "no clothes";
}

// The heads of a stretched stream are ellipses: the detector measures that on the confirmed
// person's head and says so in its candidates; a round head, or a 4:3 picture, is square.
TEST(HoughHead, MeasuresThePixelAspectOnTheConfirmedHead) {
  auto measured = [](const cv::Mat& img, cv::Point2f head, const std::string& params = "{}", cv::Size camera = {}) {
    Harness<HoughHeadDetector> hd(params);
    Target t;
    t.present = true;
    t.head = Circle{head, 22, 1};
    std::vector<double> seen;
    for (int i = 0; i < 30; ++i) {
      hd.push(HoughHeadDetector::kFrame, Frame{img, i});
      if (camera.area() > 0) hd.push(HoughHeadDetector::kPicture, Frame{cv::Mat(camera, CV_8UC3, cv::Scalar::all(0)), i});
      if (i >= 2) hd.push(HoughHeadDetector::kTarget, t);  // confirmed from the third frame on
      hd.tick();
      if (const Circles* c = hd.last(HoughHeadDetector::kHeads)) seen.push_back(c->pixel_aspect);
    }
    return seen;
  };
  for (double heading : {0.0, 90.0, 45.0}) {
    const cv::Point2f body(300, 180), head = cv::Point2f(300, 180) + ahead(heading, 11) * 1.f;
    const cv::Point2f in_picture(head.x, head.y * 0.75f);
    auto squashed = measured(stretched_person({body.x, body.y * 0.75f}, heading, 0.75), in_picture);
    ASSERT_FALSE(squashed.empty());
    EXPECT_EQ(squashed.back(), 0.75) << "stretched, heading " << heading;
    EXPECT_EQ(std::count(squashed.end() - 8, squashed.end(), 0.75), 8) << "decided once, kept";
    auto round = measured(person({300, 180}, heading, {640, 360}), head);
    ASSERT_FALSE(round.empty());
    EXPECT_EQ(round.back(), 1.0) << "square 16:9, heading " << heading;
    // The same picture shrunk from an HD camera's 1280x720 (vision.working_size): square pixels,
    // whatever its heads look like; the AR.Drone's own 640x360 is still measured.
    for (double a : measured(stretched_person({body.x, body.y * 0.75f}, heading, 0.75), in_picture, "{}", {1280, 720}))
      EXPECT_EQ(a, 1.0) << "1280x720 camera, heading " << heading;
    EXPECT_EQ(measured(stretched_person({body.x, body.y * 0.75f}, heading, 0.75), in_picture, "{}", {640, 360}).back(), 0.75);
  }
  // 4:3 pictures are square without a question; a number is taken as given.
  for (double a : measured(person({300, 240}, 0), {311, 240})) EXPECT_EQ(a, 1.0);
  for (double a : measured(person({300, 180}, 0, {640, 360}), {311, 180}, "{ pixel_aspect: 0.75 }")) EXPECT_EQ(a, 0.75);
}

// A head tracker drifts on hair like the shirt; the detector's circle on the head is where it is.
TEST(MeanShift, HeadSnapsToTheDetectedCircle) {
  cv::Mat img = person({300, 240}, 0);
  BodyRegion head;
  head.box = cv::RotatedRect({311, 240}, {44, 44}, 0);
  cv::Mat hsv, m = cv::Mat::zeros(img.size(), CV_8U);
  cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
  cv::circle(m, cv::Point(311, 240), 17, 255, cv::FILLED);
  describe(head, img, hsv, m, 2);
  cv::Mat moved = person({330, 240}, 0);  // the person stepped 19 px
  Circles det;
  det.items.push_back(Circle{{345, 244}, 22, 1});  // the detector's measure of the head
  det.items.push_back(Circle{{500, 100}, 22, 1});  // far: not this head
  Target last;
  last.present = true;
  last.head.center = {334, 246};  // the previous answer, near the head
  for (double snap : {0.6, 0.0}) {
    Harness<MeanShiftTracker> ms("{ part: head, snap: " + std::to_string(snap) + " }");
    ms.push(MeanShiftTracker::kInit, head).push(MeanShiftTracker::kFrame, Frame{img}).tick();
    ms.push(MeanShiftTracker::kFrame, Frame{moved}).push(MeanShiftTracker::kRecenter, last).push(MeanShiftTracker::kDetections, det).tick();
    const BodyRegion* r = ms.last(MeanShiftTracker::kRegion);
    ASSERT_NE(r, nullptr);
    if (snap > 0) EXPECT_LT(cv::norm(r->box.center - cv::Point2f(345, 244)), 0.01);
    else EXPECT_GT(cv::norm(r->box.center - cv::Point2f(345, 244)), 2);  // Mean Shift's own answer
  }
  // A circle further than a head's radius from where the tracker started is someone else's
  // head it slid towards (a crossing): no snap.
  Target far = last;
  far.head.center = {318, 240};
  Harness<MeanShiftTracker> ms("{ part: head }");
  ms.push(MeanShiftTracker::kInit, head).push(MeanShiftTracker::kFrame, Frame{img}).tick();
  ms.push(MeanShiftTracker::kFrame, Frame{moved}).push(MeanShiftTracker::kRecenter, far).push(MeanShiftTracker::kDetections, det).tick();
  EXPECT_GT(cv::norm(ms.last(MeanShiftTracker::kRegion)->box.center - cv::Point2f(345, 244)), 2);
}

// A colour tracker that slid off the head (onto a hand, or a shirt as bright as the cap) is
// pulled back by the detected head beside where the head was: the default snap reaches 3 radii.
TEST(MeanShift, ATrackerARadiusOffIsPulledBackToTheHead) {
  Circles det;
  det.items.push_back(Circle{{300, 240}, 20, 1});
  const cv::Point2f start(306, 240), slid(322, 246);  // the last head; Mean Shift's answer now
  EXPECT_EQ(head_detection_near(&det, slid, 20, HeadSnap::kSnap.d, start, 0), &det.items[0]);
  EXPECT_EQ(head_detection_near(&det, slid, 20, 0.6, start, 0), nullptr) << "the old reach";
  // Two radii onto the shirt (a cap of the shirt's brightness): the old 1.5 left it there.
  const cv::Point2f on_shirt(318, 275);
  EXPECT_EQ(head_detection_near(&det, on_shirt, 20, HeadSnap::kSnap.d, start, 0), &det.items[0]);
  EXPECT_EQ(head_detection_near(&det, on_shirt, 20, 1.5, start, 0), nullptr) << "the reach before";
  // ...but never to a head further than a radius from where the head was (someone else's).
  EXPECT_EQ(head_detection_near(&det, slid, 20, HeadSnap::kSnap.d, {330, 240}, 0), nullptr);
}

// The shirt's histogram against the floor: a colour both share loses its weight, the
// shirt's own keeps it.
TEST(Colour, DiscriminateKeepsWhatTellsTheObjectApart) {
  cv::Mat img(100, 200, CV_8UC3, kFloor);
  cv::rectangle(img, cv::Rect(60, 30, 40, 40), kShirt, cv::FILLED);
  cv::rectangle(img, cv::Rect(100, 30, 40, 40), kFloor * 0.9, cv::FILLED);  // half the "shirt" is floor-coloured
  cv::Mat hsv, obj = cv::Mat::zeros(img.size(), CV_8U), around;
  cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
  cv::rectangle(obj, cv::Rect(60, 30, 80, 40), 255, cv::FILLED);
  around = 255 - obj;
  BodyRegion r;
  describe(r, img, hsv, obj, 0);
  const int shirt = hsv.at<cv::Vec3b>(50, 80)[0] * kHueBins / 180, floor = hsv.at<cv::Vec3b>(50, 120)[0] * kHueBins / 180;
  const float before = r.histogram.at<float>(floor);
  discriminate(r, hsv, around);
  EXPECT_NEAR(r.histogram.at<float>(shirt), 255, 1);
  EXPECT_LT(r.histogram.at<float>(floor), 0.7 * before);
}

// One colour's HSV (OpenCV's ranges).
cv::Vec3b hsv_of(const cv::Scalar& bgr) {
  cv::Mat px(1, 1, CV_8UC3, bgr), hsv;
  cv::cvtColor(px, hsv, cv::COLOR_BGR2HSV);
  return hsv.at<cv::Vec3b>(0, 0);
}
// Gaussian sensor noise of `sigma` grey levels, saturated at 0 and 255; its own generator, so a
// test sees the same picture whether it runs alone or after others.
void add_noise(cv::Mat& img, double sigma) {
  cv::Mat noise(img.size(), CV_16SC3);
  cv::RNG rng(1);
  rng.fill(noise, cv::RNG::NORMAL, 0, sigma);
  img.convertTo(img, CV_16SC3);
  img += noise;
  img.convertTo(img, CV_8UC3);
}

TEST(AcmClothes, AcquiresTheClothesModelUnderTheHead) {
  cv::Mat img = person({300, 240}, 0);
  Harness<AcmClothes> acm("{ altitude: 3.0 }");
  Circles heads;
  heads.items.push_back(Circle{{311, 240}, 22, 1});
  acm.push(AcmClothes::kFrame, Frame{img}).push(AcmClothes::kHeads, heads).tick();
  const BodyRegion* body = acm.last(AcmClothes::kBody);
  ASSERT_NE(body, nullptr);
  EXPECT_LT(hue_distance(body->model_value, hsv_of(kShirt)[0]), 8);
  EXPECT_LT(cv::norm(body->box.center - cv::Point2f(300, 240)), 6);
  // Shoulder line vertical (heading 0 = +x): the box's long side runs along y.
  const double along = std::fmod(std::abs(body->box.angle), 180.0);
  EXPECT_NEAR(std::min(along, 180 - along), 90, 12);
  EXPECT_FALSE(body->contour.empty());
  ASSERT_NE(acm.last(AcmClothes::kHead), nullptr);
  EXPECT_LT(acm.last(AcmClothes::kHead)->model_value, 60);  // dark hair
  // A head on bare floor has no clothes under it: nothing is acquired.
  Harness<AcmClothes> none;
  cv::Mat bare(480, 640, CV_8UC3, kFloor);
  cv::circle(bare, {300, 240}, 22, kHair, cv::FILLED);
  none.push(AcmClothes::kFrame, Frame{bare}).push(AcmClothes::kHeads, heads).tick();
  EXPECT_EQ(none.last(AcmClothes::kBody), nullptr);
}

// The drone starts over its target. When the detector misses that head on the first frames (a
// child's small head, a checked shirt round it), the first head further out with clothes under it
// is not taken at once: centre_retries frames are waited for the middle one.
TEST(AcmClothes, BeforeTheFirstAcquisitionAFrameWithoutTheMiddleHeadWaits) {
  cv::Mat img = person({320, 240}, 0);
  draw_person(img, {90, 90}, 0);
  const Circles edge{{Circle{{101, 90}, 22, 1}}, 1}, both{{Circle{{101, 90}, 22, 1}, Circle{{331, 240}, 22, 1}}, 1};
  Harness<AcmClothes> acm("{ altitude: 3.0 }");  // centre_retries 5
  for (int i = 0; i < 5; ++i) {
    acm.push(AcmClothes::kFrame, Frame{img}).push(AcmClothes::kHeads, edge).tick();
    EXPECT_EQ(acm.last(AcmClothes::kBody), nullptr) << "frame " << i;
  }
  acm.push(AcmClothes::kFrame, Frame{img}).push(AcmClothes::kHeads, both).tick();
  ASSERT_NE(acm.last(AcmClothes::kBody), nullptr);
  EXPECT_LT(cv::norm(acm.last(AcmClothes::kBody)->box.center - cv::Point2f(320, 240)), 8);
  // With no one in the middle, the wait is over after centre_retries frames: the edge walker is taken.
  Harness<AcmClothes> alone("{ altitude: 3.0 }");
  for (int i = 0; i <= 5; ++i) alone.push(AcmClothes::kFrame, Frame{img}).push(AcmClothes::kHeads, edge).tick();
  ASSERT_NE(alone.last(AcmClothes::kBody), nullptr);
  EXPECT_LT(cv::norm(alone.last(AcmClothes::kBody)->box.center - cv::Point2f(90, 90)), 8);
  // centre_zone 0: no head is the middle one, the first with clothes is taken at once.
  Harness<AcmClothes> any("{ altitude: 3.0, centre_zone: 0 }");
  any.push(AcmClothes::kFrame, Frame{img}).push(AcmClothes::kHeads, edge).tick();
  EXPECT_NE(any.last(AcmClothes::kBody), nullptr);
}

// The clothes (and head) model acm_clothes takes from one frame with one head candidate, at 3 m.
struct Acquired {
  std::optional<BodyRegion> body, head;
};
Acquired acquire(const cv::Mat& img, const Circle& head) {
  Harness<AcmClothes> acm("{ altitude: 3.0 }");
  Circles heads;
  heads.items.push_back(head);
  acm.push(AcmClothes::kFrame, Frame{img}).push(AcmClothes::kHeads, heads).tick();
  Acquired a;
  if (const BodyRegion* b = acm.last(AcmClothes::kBody)) a.body = *b;
  if (const BodyRegion* h = acm.last(AcmClothes::kHead)) a.head = *h;
  return a;
}

// Dark hair under a noisy small sensor (tune/outdoors_4m_several_r5: 320x240 at 4 m, noise 8.9)
// has as many hue-trusted pixels as a cap, their hues scattered: a "cap" model of noise that
// existence never matched again (the target lost from frame 2, 0 % tracked). One hue is a cap.
TEST(AcmClothes, NoisyDarkHairIsHairAColouredCapIsACap) {
  auto head_model = [](cv::Scalar head_bgr) {
    cv::Mat img = person({300, 240}, 0);
    cv::circle(img, {311, 240}, 22, head_bgr, cv::FILLED, cv::LINE_AA);
    add_noise(img, 16);
    return acquire(img, Circle{{311, 240}, 22, 1}).head.value_or(BodyRegion{});
  };
  const BodyRegion hair = head_model(kHair);
  EXPECT_EQ(hair.channel, 2) << "modelled by hue " << hair.model_value;
  EXPECT_LT(hair.model_value, 60);
  const cv::Scalar red_cap(30, 40, 190);
  const BodyRegion cap = head_model(red_cap);
  EXPECT_EQ(cap.channel, 0);
  EXPECT_LT(hue_distance(cap.model_value, hsv_of(red_cap)[0]), 8);
}

// The ring round the head crosses the shoulders in a thin band, where shading, arms or the
// floor's edge shift the hue it samples: on tune/outdoors_3m_one_r6 the ring gave 57, the
// shirt's own pixels 49. With model_hue: shirt, acm_clothes re-centres the ring's hue on the
// shirt's own pixels: their mean hue within a band, across the wrap at red, ignoring the rest
// of the mask (a second colour of a pattern, untrusted greys).
TEST(Colour, TheHueCentreIsTheMasksOwnHueNearTheGuess) {
  auto hsv_row = [](std::vector<cv::Vec3b> px) { return cv::Mat(px, true).reshape(3, 1); };
  std::vector<cv::Vec3b> px(40, cv::Vec3b(49, 200, 150));
  for (int i = 0; i < 10; ++i) px.push_back(cv::Vec3b(51, 200, 150));   // 49.4 on average
  for (int i = 0; i < 30; ++i) px.push_back(cv::Vec3b(120, 200, 150));  // a stripe of another colour
  for (int i = 0; i < 30; ++i) px.push_back(cv::Vec3b(57, 10, 150));    // grey: its hue means nothing
  const cv::Mat hsv = hsv_row(px), all(hsv.size(), CV_8U, cv::Scalar(255));
  EXPECT_NEAR(hue_centre(hsv, all, 57, 14), 49.4, 0.05);
  cv::Mat half = all.clone();
  half.colRange(0, 40) = 0;  // only the 51s left: too few (10) to move the guess
  EXPECT_EQ(hue_centre(hsv, half, 57, 14), 57);
  // Red wraps: 178 and 2 centre on 0 (or 180), not on 90.
  std::vector<cv::Vec3b> red(20, cv::Vec3b(178, 200, 150));
  for (int i = 0; i < 20; ++i) red.push_back(cv::Vec3b(2, 200, 150));
  const cv::Mat rhsv = hsv_row(red), rall(rhsv.size(), CV_8U, cv::Scalar(255));
  EXPECT_LT(hue_distance(hue_centre(rhsv, rall, 175, 14), 0), 0.05);
}

// A dark olive shirt in dim light (BGR 20, 52, 45: V 52, chroma 32) keeps a hue a pixel of
// noise cannot move; a dark grey (chroma 4) and a pale tint (chroma 10) do not. The old rule
// (V >= 50) lost the shirt wherever a shadow or noise took it under V 50.
TEST(Colour, ADarkShirtsHueIsTrustedAGreysIsNot) {
  auto trusted = [](cv::Scalar bgr) {
    cv::Mat px(1, 1, CV_8UC3, bgr), hsv;
    cv::cvtColor(px, hsv, cv::COLOR_BGR2HSV);
    EXPECT_EQ(hue_trusted(hsv.at<cv::Vec3b>(0, 0)), hue_mask(hsv).at<uchar>(0, 0) > 0);
    return hue_trusted(hsv.at<cv::Vec3b>(0, 0));
  };
  EXPECT_TRUE(trusted({20, 52, 45}));
  EXPECT_TRUE(trusted({16, 42, 36}));  // the same shirt in shade, V 42
  EXPECT_FALSE(trusted({40, 44, 42}));
  EXPECT_FALSE(trusted({200, 210, 205}));
  EXPECT_FALSE(trusted({22, 20, 24}));  // black hair
  EXPECT_TRUE(trusted(kShirt));
}

TEST(AcmClothes, ADarkShirtInShadeUnderDarkHairIsAcquired) {
  // Grey tiles, the shirt at V 40-48 with noise (half its pixels under the old V 50 floor).
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(92, 96, 94));
  cv::ellipse(img, {300, 240}, cv::Size(55, 26), 90, 0, 360, cv::Scalar(16, 44, 38), cv::FILLED, cv::LINE_AA);
  cv::circle(img, {311, 240}, 22, cv::Scalar(18, 16, 20), cv::FILLED, cv::LINE_AA);
  add_noise(img, 4);
  const std::optional<BodyRegion> body = acquire(img, Circle{{311, 240}, 22, 1}).body;
  ASSERT_TRUE(body.has_value()) << "the dark shirt was not seen as clothes";
  EXPECT_LT(hue_distance(body->model_value, hsv_of(cv::Scalar(16, 44, 38))[0]), 8);
  EXPECT_LT(cv::norm(body->box.center - cv::Point2f(300, 240)), 8);
}

// A child from 4 m (tune/outdoors_4m_several_r1, frame 0): a torso hardly deeper than the head,
// bare arms out at the shoulders, a dark olive shirt, its own shadow on the tiles beside it.
// The ring a hand beyond the head crosses arms and floor; the shirt is as dark as the shadow
// (close in Lab): no clothes there. Just outside the hair the shoulders are still under it.
// Without noise: with it the synthetic shirt sits on the edge of the shares (6 of 20 draws at
// sigma 2 refused, 17 of 20 at 4); the rendered scene (noise 4.5) was acquired.
cv::Mat child_with_bare_arms() {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(103, 122, 140));
  cv::ellipse(img, {421, 240}, cv::Size(20, 36), 0, 0, 360, cv::Scalar(30, 42, 48), cv::FILLED, cv::LINE_AA);  // shadow
  for (int side : {-1, 1})
    cv::ellipse(img, {320, 240 + side * 31}, cv::Size(21, 5), 0, 0, 360, cv::Scalar(171, 201, 234), cv::FILLED, cv::LINE_AA);
  cv::ellipse(img, {320, 240}, cv::Size(21, 34), 0, 0, 360, cv::Scalar(14, 46, 42), cv::FILLED, cv::LINE_AA);
  cv::circle(img, {326, 240}, 16, cv::Scalar(22, 20, 24), cv::FILLED, cv::LINE_AA);
  return img;
}

TEST(AcmClothes, ANarrowChildWithBareArmsIsAcquiredJustOutsideTheHair) {
  const cv::Mat img = child_with_bare_arms();
  Circles heads;
  heads.items.push_back(Circle{{328, 240}, 18.8f, 1});  // the detector's circle takes in some shirt
  Harness<AcmClothes> acm("{ altitude: 4.0 }");
  acm.push(AcmClothes::kFrame, Frame{img}).push(AcmClothes::kHeads, heads).tick();
  const BodyRegion* body = acm.last(AcmClothes::kBody);
  ASSERT_NE(body, nullptr) << "the child's shirt was not seen as clothes";
  EXPECT_LT(hue_distance(body->model_value, hsv_of(cv::Scalar(14, 46, 42))[0]), 8);
  EXPECT_LT(cv::norm(body->box.center - cv::Point2f(320, 240)), 8);
  Harness<AcmClothes> outer_only("{ altitude: 4.0, inner_ring: false }");
  outer_only.push(AcmClothes::kFrame, Frame{img}).push(AcmClothes::kHeads, heads).tick();
  EXPECT_EQ(outer_only.last(AcmClothes::kBody), nullptr) << "the test no longer needs the inner ring";
}

// silhouette_size's width is the ground's, whatever the stretch and the heading: the child
// (72 px across the shoulders) turned by 35 deg, then squeezed to 3/4 height.
TEST(AcmClothes, TheSilhouetteSpanIsMeasuredOnTheGround) {
  const cv::Mat child = child_with_bare_arms();
  const cv::Scalar floor(103, 122, 140);
  for (double angle : {0.0, 35.0}) {
    cv::Mat turned;
    cv::warpAffine(child, turned, cv::getRotationMatrix2D({320, 240}, angle, 1), child.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, floor);
    // The head (6 px ahead of the body's middle along +x before turning) and the shoulder line
    // (along y before turning), turned: OpenCV's rotation is counter-clockwise on screen.
    const double a = -angle * CV_PI / 180;
    const cv::Point2f head(float(320 + 8 * std::cos(a)), float(240 + 8 * std::sin(a)));
    for (double aspect : {1.0, 0.75}) {
      cv::Mat pic;
      cv::resize(turned, pic, cv::Size(640, cvRound(480 * aspect)), 0, 0, cv::INTER_AREA);
      cv::Mat hsv;
      cv::cvtColor(pic, hsv, cv::COLOR_BGR2HSV);
      const cv::Point2f c(320, float(240 * aspect)), h(head.x, float(head.y * aspect));
      // The shoulder line's direction in the picture.
      const double img = std::atan2(std::sin(a + CV_PI / 2) * aspect, std::cos(a + CV_PI / 2)) * 180 / CV_PI;
      const cv::RotatedRect torso(c, cv::Size2f(72, 30), float(img));
      const double span = silhouette_span(hsv, torso, Circle{h, 16, 1}, hsv_of(cv::Scalar(14, 46, 42))[0], 14, 30, 10, 70, 14, aspect);
      EXPECT_NEAR(span, 72, 4) << "turned " << angle << ", aspect " << aspect;
    }
  }
  // A seam of the floor's colour, 3 px, across both shoulders (a check, a stripe): it ends
  // each side with a 2 px gap allowed, not with 5 (silhouette_gap 0.03 m at 4 m).
  cv::Mat seamed = child.clone(), seamed_hsv;
  for (int y : {212, 266}) cv::rectangle(seamed, cv::Rect(280, y, 80, 3), floor, cv::FILLED);
  cv::cvtColor(seamed, seamed_hsv, cv::COLOR_BGR2HSV);
  const cv::RotatedRect upright({320, 240}, {72, 30}, 90);
  const double shirt = hsv_of(cv::Scalar(14, 46, 42))[0];
  EXPECT_NEAR(silhouette_span(seamed_hsv, upright, Circle{{326, 240}, 16, 1}, shirt, 14, 30, 10, 70, 14, 1, 5), 72, 4);
  EXPECT_LT(silhouette_span(seamed_hsv, upright, Circle{{326, 240}, 16, 1}, shirt, 14, 30, 10, 70, 14, 1, 2), 60);
  cv::Mat hsv;
  cv::cvtColor(cv::Mat(480, 640, CV_8UC3, floor), hsv, cv::COLOR_BGR2HSV);
  EXPECT_LT(silhouette_span(hsv, cv::RotatedRect({320, 240}, {72, 30}, 90), Circle{{320, 240}, 16, 1}, 10, 14, 30, 10, 70, 14), 0)
      << "no one there: both sides end at once, at nothing";
}

// A child's head is nearly an adult's, so the camera model's box (0.5 m, 82.5 px at 4 m) is an
// adult's. silhouette_size measures the child's own width where the floor begins again: the
// shirt and the bare arms, 204-276 px across the shoulders; not the cast shadow beside it. The
// median of seven such widths, on the acquisition's picture and the next ones (where the final
// target was), re-sizes the model.
TEST(AcmClothes, TheSilhouetteSizesTheBodyModelOfAChild) {
  const cv::Mat img = child_with_bare_arms();
  Circles heads;
  heads.items.push_back(Circle{{328, 240}, 18.8f, 1});
  // The body model's long side after 8 frames, and how many models were emitted.
  auto sized = [&](const cv::Mat& pic, const char* params) {
    Harness<AcmClothes> acm(params);
    acm.push(AcmClothes::kFrame, Frame{pic}).push(AcmClothes::kHeads, heads).tick();
    const BodyRegion* body = acm.last(AcmClothes::kBody);
    if (!body) return std::pair(-1.f, 0);
    Target last;
    last.present = true, last.head = heads.items[0], last.body = body->box;
    for (int i = 1; i <= 8; ++i)
      acm.push(AcmClothes::kFrame, Frame{pic, i}).push(AcmClothes::kHeads, heads).push(AcmClothes::kLast, last).tick();
    const auto all = acm.outputs(AcmClothes::kBody);
    const cv::Size2f s = all.back().box.size;
    return std::pair(std::max(s.width, s.height), int(all.size()));
  };
  const auto [adult, once] = sized(img, "{ altitude: 4.0, silhouette_size: 0 }");
  EXPECT_NEAR(adult, 82.5, 0.5) << "the camera model's adult";
  EXPECT_EQ(once, 1);
  const auto [whole, n] = sized(img, "{ altitude: 4.0, silhouette_size: 1 }");
  EXPECT_NEAR(whole, 72, 4);
  EXPECT_EQ(n, 2) << "acquired, then re-sized once";
  EXPECT_NEAR(sized(img, "{ altitude: 4.0, silhouette_size: 0.5 }").first, std::sqrt(72 * 82.5), 3);
  // With a camera model of 0.4 m shoulders the box is 66 px, narrower than the child's 72: by default
  // the model is not grown (a grown box takes in a same-clothes walker crossing); with
  // silhouette_grow it is.
  const auto [kept, one] = sized(img, "{ altitude: 4.0, body_width: 0.4 }");
  EXPECT_NEAR(kept, 66, 0.5);
  EXPECT_EQ(one, 1);
  EXPECT_NEAR(sized(img, "{ altitude: 4.0, body_width: 0.4, silhouette_grow: true }").first, 72, 4);
  // A cast shadow beside one shoulder, on the floor only: the two sides disagree, nothing is
  // measured, and the camera model's size stays.
  cv::Mat shaded = img.clone(), shadow = cv::Mat::zeros(img.size(), CV_8U), floor;
  cv::ellipse(shadow, {320, 290}, cv::Size(22, 30), 0, 0, 360, 255, cv::FILLED);
  cv::inRange(img, cv::Scalar(103, 122, 140), cv::Scalar(103, 122, 140), floor);
  shaded.setTo(cv::Scalar(30, 42, 48), shadow & floor);
  const auto [shade, unsized] = sized(shaded, "{ altitude: 4.0, silhouette_size: 1 }");
  EXPECT_NEAR(shade, 82.5, 0.5);
  EXPECT_EQ(unsized, 1);
}

// tune/simple_3m_one_r1, frame 0: the grey-haired target's head was not yet a candidate, a circle
// inside its purple shirt was. The inner ring round that circle is all shirt; the circle itself
// is of the shirt's colour: not a head.
TEST(AcmClothes, ACircleInsideTheShirtIsNoHeadForTheInnerRing) {
  cv::Mat img(480, 640, CV_8UC3, kFloor);
  cv::ellipse(img, {320, 240}, cv::Size(28, 40), 0, 0, 360, cv::Scalar(201, 5, 149), cv::FILLED, cv::LINE_AA);
  cv::circle(img, {332, 240}, 20, cv::Scalar(124, 124, 128), cv::FILLED, cv::LINE_AA);
  Circles heads;
  heads.items.push_back(Circle{{320, 212}, 15.9f, 1});
  Harness<AcmClothes> acm("{ altitude: 3.0 }");
  acm.push(AcmClothes::kFrame, Frame{img}).push(AcmClothes::kHeads, heads).tick();
  EXPECT_EQ(acm.last(AcmClothes::kBody), nullptr);
  heads.items.front() = Circle{{332, 240}, 20, 1};  // the real head, once found
  Harness<AcmClothes> real("{ altitude: 3.0 }");
  real.push(AcmClothes::kFrame, Frame{img}).push(AcmClothes::kHeads, heads).tick();
  EXPECT_NE(real.last(AcmClothes::kBody), nullptr);
}

// A striped shirt: its main hue is under a third of the ring round the head, the white
// stripes and the arms the rest. What is not floor (the floor learned from further out) is
// the clothes; the study's one-hue test misses it.
TEST(AcmClothes, AStripedShirtIsClothes) {
  cv::Mat img(480, 640, CV_8UC3, kFloor);
  const cv::Scalar skin(110, 140, 190);
  cv::Mat shirt(img.size(), CV_8U, cv::Scalar(0)), stripes(img.size(), CV_8U, cv::Scalar(0));
  cv::ellipse(shirt, {300, 240}, cv::Size(30, 62), 0, 0, 360, 255, cv::FILLED);
  for (int x = 270; x < 334; x += 12) cv::rectangle(stripes, cv::Rect(x, 170, 6, 140), 255, cv::FILLED);
  img.setTo(kShirt, shirt);
  img.setTo(cv::Scalar(235, 235, 235), shirt & stripes);
  cv::line(img, {300, 190}, {330, 176}, skin, 12);  // bare arms
  cv::line(img, {300, 290}, {270, 304}, skin, 12);
  const Circle head{{311, 240}, 22, 1};
  cv::circle(img, head.center, 22, skin, cv::FILLED, cv::LINE_AA);  // a bald head
  cv::Mat hsv;
  cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
  const double ring = 22 + 0.07 * 220;  // 3 m
  EXPECT_LT(hue_distance(clothes_hue_around(hsv, head, ring, RingTest{0.35, 7, 14}), hsv_of(kShirt)[0]), 8);
  EXPECT_LT(clothes_hue_around(hsv, head, ring, RingTest{0.35, 7, 0}), 0) << "the study's test";
  // The node acquires it; with floor_distance 0 (every sample counts) it does not.
  for (const std::string floor : {"14", "0"}) {
    Harness<AcmClothes> acm("{ altitude: 3.0, floor_distance: " + floor + " }");
    Circles heads;
    heads.items.push_back(head);
    acm.push(AcmClothes::kFrame, Frame{img}).push(AcmClothes::kHeads, heads).tick();
    EXPECT_EQ(acm.last(AcmClothes::kHead) != nullptr, floor == "14") << "floor_distance " << floor;
  }
}

BodyRegion clothes_model(const cv::Mat& img, cv::Point2f c) {
  cv::Mat hsv;
  cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
  cv::Mat mask = hue_band(hsv, 0, 180) & hue_mask(hsv);
  cv::Mat blue = hue_band(hsv, 105, 10);
  mask &= ~blue;
  BodyRegion r;
  describe(r, img, hsv, mask, 0);
  r.box = cv::RotatedRect(c, cv::Size2f(110, 53), 90);
  return r;
}

// A teal shirt on a light-blue floor, their hues a few steps apart (tune/simple_3m_one_r2: the
// chain tracked bare floor for 540 frames). Hue alone cannot tell them; saturation and
// brightness can. The model is the one acquisition gives (joint colours against the floor).
// A tiled floor, a quarter of its tiles within the shirt's hue band (the rest just outside it:
// acquisition still sees a shirt there); `plain`: all of it in the band.
const cv::Scalar kTealShirt(137, 125, 20), kBlueFloor(210, 175, 80), kBlueTile(220, 160, 80);
cv::Mat teal_floor(bool plain = false) {
  cv::Mat img(480, 640, CV_8UC3, plain ? kBlueFloor : kBlueTile);
  for (int y = 0; y < img.rows && !plain; y += 32)
    for (int x = 0; x < img.cols; x += 32) cv::rectangle(img, cv::Rect(x, y, 16, 16), kBlueFloor, cv::FILLED);
  return img;
}
cv::Mat teal_person(cv::Point2f body) {
  cv::Mat img = teal_floor();
  cv::ellipse(img, body, cv::Size(55, 26), 90, 0, 360, kTealShirt, cv::FILLED, cv::LINE_AA);
  cv::circle(img, body + cv::Point2f(11, 0), 22, kHair, cv::FILLED, cv::LINE_AA);
  return img;
}
std::pair<BodyRegion, BodyRegion> acquire_teal(cv::Point2f body) {
  Harness<AcmClothes> acm("{ altitude: 3.0 }");
  Circles heads;
  heads.items.push_back(Circle{body + cv::Point2f(11, 0), 22, 1});
  acm.push(AcmClothes::kFrame, Frame{teal_person(body)}).push(AcmClothes::kHeads, heads).tick();
  if (!acm.last(AcmClothes::kBody) || !acm.last(AcmClothes::kHead)) return {};
  return {*acm.last(AcmClothes::kBody), *acm.last(AcmClothes::kHead)};
}

TEST(Colour, JointColoursTellAShirtFromAFloorOfItsHue) {
  const cv::Vec3b shirt = hsv_of(kTealShirt), floor = hsv_of(kBlueFloor);
  ASSERT_LE(hue_distance(shirt[0], floor[0]), 7) << "the scene must fool the one-channel test";
  const auto [body, head] = acquire_teal({300, 240});
  ASSERT_FALSE(body.colours.empty());
  EXPECT_EQ(body.colours.dims, 3);
  EXPECT_GT(joint_at(body.colours, shirt), 200);
  EXPECT_LT(joint_at(body.colours, floor), 40);
  EXPECT_EQ(joint_at(body.colours, hsv_of(cv::Scalar(0, 0, 255))), 128) << "a colour neither showed: no opinion";
  EXPECT_EQ(joint_at(cv::Mat(), floor), 128) << "no model: no opinion";
  EXPECT_EQ(joint_at(cv::Mat(4, 4, CV_32F, cv::Scalar(0)), floor), 128) << "a model of another shape: none";
  // The labelling's clothes pixels: the shirt, not the floor (without the joint model, both).
  cv::Mat hsv;
  cv::cvtColor(teal_person({300, 240}), hsv, cv::COLOR_BGR2HSV);
  const cv::Mat with = clothes_pixels(hsv, body, 7);
  BodyRegion hue_only = body;
  hue_only.colours.release();
  const cv::Mat without = clothes_pixels(hsv, hue_only, 7);
  EXPECT_TRUE(with.at<uchar>(280, 300) && without.at<uchar>(280, 300)) << "the shirt";
  EXPECT_EQ(with.at<uchar>(8, 8), 0) << "a floor tile of the shirt's hue";
  EXPECT_NE(without.at<uchar>(8, 8), 0);
}

// `got` against cv::morphologyEx(op) with the elliptical kernel of 2r+1: different only within 2 px of
// the kernel result's edge (its raster disc against a chamfer one), and there on under 2 % of it.
void expect_like_the_kernel(const cv::Mat& got, const cv::Mat& m, int op, int r) {
  cv::Mat want, rim;
  cv::morphologyEx(m, want, op, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
  cv::morphologyEx(want, rim, cv::MORPH_GRADIENT, cv::Mat::ones(5, 5, CV_8U));
  EXPECT_EQ(cv::countNonZero((got != want) & ~rim), 0) << "r " << r;
  EXPECT_LT(cv::countNonZero(got != want), 0.02 * cv::countNonZero(want)) << "r " << r;
}

// open_disc (two distance transforms) is OpenCV's opening with an elliptical kernel of 2r+1 up to
// the rim (the kernel is a raster disc, the transform's a chamfer one: corners differ by a pixel or
// two): bands thinner than the disc go, a torso stays, and so does the gap between two torsos.
TEST(Colour, TheDiscOpeningIsTheEllipseKernelsUpToTheRim) {
  cv::Mat m = cv::Mat::zeros(200, 240, CV_8U);
  for (int x = 40; x < 120; x += 10) cv::rectangle(m, cv::Rect(x, 40, 4, 100), 255, cv::FILLED);  // 4 px bands
  cv::rectangle(m, cv::Rect(150, 40, 30, 100), 255, cv::FILLED);
  cv::rectangle(m, cv::Rect(196, 40, 30, 100), 255, cv::FILLED);
  cv::circle(m, {60, 175}, 2, 255, cv::FILLED);  // a speck
  for (const int r : {3, 6}) {
    const cv::Mat got = open_disc(m, r);
    expect_like_the_kernel(got, m, cv::MORPH_OPEN, r);
    EXPECT_EQ(cv::countNonZero(got(cv::Rect(38, 40, 90, 100))), 0) << "the bands are gone, r " << r;
    EXPECT_EQ(cv::countNonZero(got(cv::Rect(50, 165, 20, 20))), 0) << "the speck is gone, r " << r;
    EXPECT_EQ(cv::countNonZero(got(cv::Rect(160, 60, 10, 60))), 600) << "a torso stays, r " << r;
    EXPECT_EQ(cv::countNonZero(got(cv::Rect(182, 40, 12, 100))), 0) << "the gap stays, r " << r;
  }
  EXPECT_EQ(cv::countNonZero(open_disc(m, 0.5) != m), 0) << "under a pixel: the mask as it is";
}

// close_disc is OpenCV's closing with an elliptical kernel of 2r+1 up to the rim, the same way: the
// gaps of a striped shirt (thinner than the disc) fill, a gap wider than the disc between two
// torsos stays, nothing grows out of nothing.
TEST(Colour, TheDiscClosingIsTheEllipseKernelsUpToTheRim) {
  cv::Mat m = cv::Mat::zeros(200, 260, CV_8U);
  for (int x = 40; x < 120; x += 8) cv::rectangle(m, cv::Rect(x, 40, 4, 100), 255, cv::FILLED);  // 4 px gaps
  cv::rectangle(m, cv::Rect(150, 40, 30, 100), 255, cv::FILLED);
  cv::rectangle(m, cv::Rect(210, 40, 30, 100), 255, cv::FILLED);  // 30 px apart
  for (const int r : {3, 6, 13}) {
    const cv::Mat got = close_disc(m, r);
    expect_like_the_kernel(got, m, cv::MORPH_CLOSE, r);
    EXPECT_EQ(cv::countNonZero(got(cv::Rect(44, 50, 68, 80))), 68 * 80) << "the stripes' gaps are filled, r " << r;
    EXPECT_EQ(cv::countNonZero(got(cv::Rect(185, 40, 20, 100))), 0) << "the gap between torsos stays, r " << r;
    EXPECT_EQ(cv::countNonZero(got(cv::Rect(0, 0, 30, 30))), 0) << "nothing grows from nothing, r " << r;
  }
  EXPECT_EQ(cv::countNonZero(close_disc(m, 0.5) != m), 0) << "under a pixel: the mask as it is";
  EXPECT_EQ(cv::countNonZero(close_disc(cv::Mat::zeros(50, 50, CV_8U), 6)), 0) << "an empty mask stays empty";
}

TEST(Existence, AFloorOfTheShirtsHueIsNotTheShirt) {
  auto [body, head] = acquire_teal({300, 240});
  ASSERT_FALSE(body.colours.empty());
  const cv::Mat img = teal_person({300, 240});
  for (const bool contrast : {true, false}) {
    Harness<Existence> e(contrast ? "{}" : "{ contrast: false }");
    e.push(Existence::kFrame, Frame{img}).push(Existence::kHead, head).push(Existence::kBody, body).tick();
    EXPECT_TRUE(e.last(Existence::kTarget)->present) << "on the person, contrast " << contrast;
    // Trackers that slid onto a floor of the shirt's hue, the head window onto a dark patch there.
    cv::Mat slid = teal_floor(true);
    cv::circle(slid, {511, 100}, 22, kHair, cv::FILLED);
    BodyRegion b = body, h = head;
    b.box.center = {500, 100}, h.box.center = {511, 100};
    e.push(Existence::kFrame, Frame{slid}).push(Existence::kHead, h).push(Existence::kBody, b).tick();
    EXPECT_EQ(e.last(Existence::kTarget)->present, !contrast) << "on the floor, contrast " << contrast;
  }
}

// The clothes tracker shifts on the joint colours: the floor's tiles of the shirt's hue do not
// pull it (with joint: false they do, off the shirt within 10 frames).
TEST(MeanShift, AShirtOnAFloorOfItsHueIsFollowed) {
  const auto [body, head] = acquire_teal({200, 240});
  ASSERT_FALSE(body.colours.empty());
  for (const bool joint : {true, false}) {
    Harness<MeanShiftTracker> ms(joint ? "{}" : "{ joint: false }");
    ms.push(MeanShiftTracker::kInit, body);
    double worst = 0;
    for (int i = 0; i < 30; ++i) {
      const cv::Point2f c(200.f + 6 * i, 240.f + 2 * i);
      ms.push(MeanShiftTracker::kFrame, Frame{teal_person(c)}).tick();
      const BodyRegion* r = ms.last(MeanShiftTracker::kRegion);
      ASSERT_NE(r, nullptr);
      worst = std::max(worst, cv::norm(r->box.center - c));
    }
    if (joint) EXPECT_LT(worst, 8);
    else EXPECT_GT(worst, 20) << "the one-channel histogram should slide onto the floor here";
  }
}

TEST(MeanShift, FollowsAMovingShirt) {
  Harness<MeanShiftTracker> ms;
  cv::Mat first = person({200, 240}, 0);
  ms.push(MeanShiftTracker::kInit, clothes_model(first, {200, 240}));
  for (int i = 0; i < 30; ++i) {
    const cv::Point2f c(200.f + 6 * i, 240.f + 2 * i);
    ms.push(MeanShiftTracker::kFrame, Frame{person(c, 0)}).tick();
    const BodyRegion* r = ms.last(MeanShiftTracker::kRegion);
    ASSERT_NE(r, nullptr);
    EXPECT_LT(cv::norm(r->box.center - c), 6) << "frame " << i;
  }
}

// A dark-haired head's tracked region at `c`: hair is judged by brightness.
BodyRegion dark_head(cv::Point2f c) {
  BodyRegion head;
  head.box = cv::RotatedRect(c, {44, 44}, 0);
  head.model_value = 24;
  head.channel = 2;
  return head;
}

TEST(Existence, PresentThenLostWithMissingCount) {
  cv::Mat img = person({300, 240}, 0);
  BodyRegion body = clothes_model(img, {300, 240});
  const BodyRegion head = dark_head({311, 240});
  Harness<Existence> e;
  e.push(Existence::kFrame, Frame{img}).push(Existence::kHead, head).push(Existence::kBody, body).tick();
  EXPECT_TRUE(e.last(Existence::kTarget)->present);
  cv::Mat empty(480, 640, CV_8UC3, kFloor);
  for (int i = 0; i < 3; ++i) e.push(Existence::kFrame, Frame{empty}).push(Existence::kHead, head).push(Existence::kBody, body).tick();
  EXPECT_FALSE(e.last(Existence::kTarget)->present);
  EXPECT_EQ(e.last(Existence::kTarget)->missing, 3);
}

// A striped shirt under the head: the head covers the middle of the clothes window and half of
// the rest is stripes. Leaving the head's disc out, the shirt is there; the study's whole
// window (skip_head false) loses the target that is in plain view.
TEST(Existence, TheHeadOverTheTorsoIsNotMissingClothes) {
  cv::Mat img(480, 640, CV_8UC3, kFloor);
  cv::Mat shirt(img.size(), CV_8U, cv::Scalar(0)), stripes(img.size(), CV_8U, cv::Scalar(0));
  cv::ellipse(shirt, {300, 240}, cv::Size(30, 62), 0, 0, 360, 255, cv::FILLED);
  for (int x = 270; x < 334; x += 10) cv::rectangle(stripes, cv::Rect(x, 170, 5, 140), 255, cv::FILLED);
  img.setTo(kShirt, shirt);
  img.setTo(cv::Scalar(235, 235, 235), shirt & stripes);
  cv::circle(img, {306, 240}, 22, kHair, cv::FILLED, cv::LINE_AA);
  BodyRegion body = clothes_model(img, {300, 240});
  body.box = cv::RotatedRect({300, 240}, {124, 56}, 90);
  const BodyRegion head = dark_head({306, 240});
  for (const bool skip : {true, false}) {
    Harness<Existence> e(skip ? "{}" : "{ skip_head: false }");
    e.push(Existence::kFrame, Frame{img}).push(Existence::kHead, head).push(Existence::kBody, body).tick();
    EXPECT_EQ(e.last(Existence::kTarget)->present, skip) << "skip_head " << skip;
  }
}

// A shirt whose stripes have the floor's colour, 7 px of floor colour to 3 of shirt: under 30 %
// of the clothes window is ever the shirt's hue, on any frame (tune/outdoors_3m_one_r2). With
// the acquisition's share as the bar the person is there; the floor beside him is not; a fixed
// bar (min_body_relative 0, or no `acquired`) loses him in plain view.
TEST(Existence, TheBarAdaptsToAShirtStripedWithTheFloorsColour) {
  auto striped = [](cv::Point2f at) {
    cv::Mat img(480, 640, CV_8UC3, kFloor);
    cv::Mat shirt(img.size(), CV_8U, cv::Scalar(0)), stripes(img.size(), CV_8U, cv::Scalar(0));
    cv::ellipse(shirt, at, cv::Size(30, 62), 0, 0, 360, 255, cv::FILLED);
    for (int x = 0; x < img.cols; x += 10) cv::rectangle(stripes, cv::Rect(x + 3, 0, 7, img.rows), 255, cv::FILLED);
    img.setTo(kShirt, shirt & ~stripes);
    cv::circle(img, at + cv::Point2f(6, 0), 22, kHair, cv::FILLED, cv::LINE_AA);
    return img;
  };
  const cv::Mat first = striped({300, 240});
  BodyRegion body = clothes_model(first, {300, 240});
  body.box = cv::RotatedRect({300, 240}, {124, 56}, 90);
  const BodyRegion head = dark_head({306, 240});
  auto judge = [&](const std::string& params, bool acquired) {
    Harness<Existence> e(params);
    e.push(Existence::kFrame, Frame{first}).push(Existence::kHead, head).push(Existence::kBody, body);
    if (acquired) e.push(Existence::kAcquired, body);
    e.tick();
    std::vector<bool> seen{e.last(Existence::kTarget)->present};
    // He walks on (the trackers with him); then the trackers slide onto bare floor.
    BodyRegion b = body, h = head;
    b.box.center = {340, 250}, h.box.center = {346, 250};
    e.push(Existence::kFrame, Frame{striped({340, 250})}).push(Existence::kHead, h).push(Existence::kBody, b).tick();
    seen.push_back(e.last(Existence::kTarget)->present);
    b.box.center = {520, 100}, h.box.center = {526, 100};
    cv::Mat floor = striped({340, 250});
    cv::circle(floor, {526, 100}, 22, kHair, cv::FILLED, cv::LINE_AA);  // a dark patch where the head window went
    e.push(Existence::kFrame, Frame{floor}).push(Existence::kHead, h).push(Existence::kBody, b).tick();
    seen.push_back(e.last(Existence::kTarget)->present);
    return seen;
  };
  EXPECT_EQ(judge("{}", true), (std::vector<bool>{true, true, false}));
  EXPECT_EQ(judge("{ min_body_relative: 0 }", true), (std::vector<bool>{false, false, false}));
  EXPECT_EQ(judge("{}", false), (std::vector<bool>{false, false, false}));
}

// Seen from above the arms swing beside the torso, one forward and one back: the moments
// of the whole mask turn with them, the torso inside an ellipse of its size does not.
TEST(TorsoPose, SwingingArmsDoNotTurnTheShoulders) {
  const cv::Point2f at(320, 240);
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8U);
  cv::ellipse(mask, at, cv::Size(59, 26), 90, 0, 360, cv::Scalar(255), cv::FILLED);  // shoulders along y
  cv::ellipse(mask, at + cv::Point2f(22, -52), cv::Size(22, 9), 0, 0, 360, cv::Scalar(255), cv::FILLED);  // arm forward
  cv::ellipse(mask, at + cv::Point2f(-22, 52), cv::Size(22, 9), 0, 0, 360, cv::Scalar(255), cv::FILLED);  // arm back
  auto off_axis = [](float angle, float width, float height) {
    const float a = width >= height ? angle : angle + 90;  // the long side's angle
    return std::abs(std::remainder(a - 90.f, 180.f));
  };
  const cv::RotatedRect whole = moment_box(mask);
  const float whole_off = off_axis(whole.angle, whole.size.width, whole.size.height);
  EXPECT_GT(whole_off, 4);  // the arms turn it
  const cv::RotatedRect torso = torso_pose(mask, cv::RotatedRect(whole.center, cv::Size2f(110, 53), whole.angle));
  EXPECT_LT(off_axis(torso.angle, torso.size.width, torso.size.height), whole_off / 3) << torso.angle << " " << whole_off;
  EXPECT_LT(cv::norm(torso.center - at), 0.7) << torso.center;
}

TEST(ParticularPerson, NearestSameClothesPersonAndNoJumps) {
  // Two people in the same shirt; the target was last at the left one.
  cv::Mat img = person({250, 240}, 0);
  cv::Mat other = person({400, 240}, 0);
  other(cv::Rect(330, 0, 310, 480)).copyTo(img(cv::Rect(330, 0, 310, 480)));
  const BodyRegion model = clothes_model(img, {250, 240});
  Target last;
  last.present = true;
  last.body = cv::RotatedRect({255, 240}, {110, 53}, 90);
  last.head.center = {266, 240};
  Target drifted = last;  // the trackers slid towards the other person
  drifted.body.center = {330, 240};
  drifted.head.center = {341, 240};
  Harness<ParticularPerson> pp("{ max_jump: 30, window: 4 }");
  pp.push(ParticularPerson::kFrame, Frame{img}).push(ParticularPerson::kTarget, drifted)
      .push(ParticularPerson::kBody, model).push(ParticularPerson::kLast, last).tick();
  const Target* t = pp.last(ParticularPerson::kOut);
  ASSERT_NE(t, nullptr);
  EXPECT_TRUE(t->present);
  EXPECT_LT(std::abs(t->body.center.x - 250), 6) << t->body.center;
  // Last seen far from anyone: a 150 px jump is not the same person.
  Target far = last;
  far.body.center = {100, 240};  // the nearest shirt (x 250) is 150 px away
  pp.push(ParticularPerson::kFrame, Frame{img}).push(ParticularPerson::kTarget, drifted)
      .push(ParticularPerson::kBody, model).push(ParticularPerson::kLast, far).tick();
  EXPECT_FALSE(pp.last(ParticularPerson::kOut)->present);
}

// Seen from above a cap splits the shirt into two shoulder lobes (it is neither shirt nor
// dark hair): with join_head the body is still the whole person under the cap, not one lobe.
TEST(ParticularPerson, ACapDoesNotSplitTheBodyInTwo) {
  const cv::Point2f at(320, 240);
  cv::Mat img(480, 640, CV_8UC3, kFloor);
  cv::ellipse(img, at, cv::Size(55, 26), 90, 0, 360, kShirt, cv::FILLED, cv::LINE_AA);  // walking right
  cv::circle(img, at + ahead(0, 11), 22, cv::Scalar(40, 200, 230), cv::FILLED, cv::LINE_AA);  // a yellow cap
  const BodyRegion model = clothes_model(person(at, 0), at);
  Target t;
  t.present = true;
  t.head.center = at + ahead(0, 11);
  t.head.radius = 22;
  Target last = t;
  last.body = cv::RotatedRect(at, {110, 53}, 90);
  t.body = cv::RotatedRect(at + cv::Point2f(0, 25), {110, 53}, 90);  // the tracker slid onto the lower lobe
  Harness<ParticularPerson> pp("{ join_head: true }");
  pp.push(ParticularPerson::kFrame, Frame{img}).push(ParticularPerson::kTarget, t).push(ParticularPerson::kBody, model)
      .push(ParticularPerson::kLast, last).tick();
  const Target* out = pp.last(ParticularPerson::kOut);
  ASSERT_TRUE(out && out->present);
  EXPECT_LT(cv::norm(out->body.center - at), 8) << out->body.center;
}

// The shirt runs into a gym mat of its colour: no component is a person's size any more,
// and the body window slides onto the mat. The body stays under the head, where it was
// relative to it, the shoulders across that offset.
TEST(ParticularPerson, AShirtMergedWithAMatStaysUnderItsHead) {
  const cv::Point2f at(320, 240);
  cv::Mat img = person(at, 0);
  const BodyRegion model = clothes_model(img, at);
  Target t;
  t.present = true;
  t.head = Circle{at + ahead(0, 11), 22, 1};
  t.body = cv::RotatedRect(at, {110, 53}, 90);
  Harness<ParticularPerson> pp;
  pp.push(ParticularPerson::kFrame, Frame{img, 0}).push(ParticularPerson::kTarget, t).push(ParticularPerson::kBody, model)
      .push(ParticularPerson::kLast, t).tick();
  ASSERT_TRUE(pp.last(ParticularPerson::kOut)->present);
  cv::Mat merged = img.clone();
  cv::rectangle(merged, cv::Rect(150, 255, 400, 200), kShirt, cv::FILLED);  // the mat, touching the shirt's end
  draw_person(merged, at, 0);
  Target slid = t;
  slid.body.center = at + cv::Point2f(-40, 70);
  pp.push(ParticularPerson::kFrame, Frame{merged, 1}).push(ParticularPerson::kTarget, slid)
      .push(ParticularPerson::kBody, model).push(ParticularPerson::kLast, *pp.last(ParticularPerson::kOut)).tick();
  const Target* out = pp.last(ParticularPerson::kOut);
  ASSERT_TRUE(out && out->present);
  EXPECT_LT(cv::norm(out->body.center - at), 3) << out->body.center;
  EXPECT_LT(std::abs(std::remainder(out->body.angle - 90.f, 180.f)), 3) << out->body.angle;
}

// A walker in the same shirt crosses over the target, much faster than it: the two shirts
// merge into one blob and the trackers are dragged to the blob's middle. With the
// prediction the target is held through the crossing and is still the target after it.
double crossing_worst_error(const std::string& params) {
  const cv::Point2f target0(400, 240), target_v(-2, 0), other0(520, 360), other_v(-10, -10);
  const BodyRegion model = clothes_model(person(target0, 180), target0);
  Harness<ParticularPerson> pp(params);
  Target last;
  last.present = true;
  last.body = cv::RotatedRect(target0, {110, 53}, 0);
  last.head.center = target0 + ahead(180, 11);
  double worst = 0;
  for (int i = 1; i <= 24; ++i) {
    const cv::Point2f target = target0 + target_v * float(i), other = other0 + other_v * float(i);
    cv::Mat img(480, 640, CV_8UC3, kFloor);
    draw_person(img, target, 180);
    draw_person(img, other, 135);
    // What the trackers report: the body window pulled halfway when the two shirts
    // touch, the head window only once the heads are nearly on each other.
    Target seen = last;
    seen.missing = 0;
    const double apart = cv::norm(target - other);
    seen.body.center = apart < 110 ? (target + other) / 2 : target;
    seen.head.center = (apart < 45 ? (target + other) / 2 : target) + ahead(180, 11);
    Prediction pred;  // constant velocity from the last output, as the Kalman gives it
    pred.position = last.body.center + target_v;
    pred.velocity = target_v;
    pp.push(ParticularPerson::kFrame, Frame{img, i}).push(ParticularPerson::kTarget, seen)
        .push(ParticularPerson::kBody, model).push(ParticularPerson::kLast, last).push(ParticularPerson::kPrediction, pred).tick();
    const Target* out = pp.last(ParticularPerson::kOut);
    if (!out || !out->present) return 1e9;  // lost it: as bad as any error
    worst = std::max(worst, double(cv::norm(out->body.center - target)));
    last = *out;
  }
  return worst;
}

TEST(ParticularPerson, HoldsTheTargetThroughASameClothesCrossing) {
  // The shirts touch for about 12 frames here: coast_max must cover them.
  EXPECT_LT(crossing_worst_error("{ window: 4, coast_max: 20 }"), 12);
  // Negative control: without the merge rule the same crossing takes the target away.
  EXPECT_GT(crossing_worst_error("{ window: 4, merge: 10, head_body: 2 }"), 30);
}

// A target standing at `at` (heading 180), fed to ParticularPerson frame by frame with the
// Kalman's prediction `pred` (by default: where it stands).
struct PersonFeed {
  Harness<ParticularPerson> pp;
  BodyRegion model;
  Target last;
  Prediction pred;
  PersonFeed(const std::string& params, const cv::Mat& alone, cv::Point2f at) : pp(params), model(clothes_model(alone, at)) {
    last.present = true;
    last.body = cv::RotatedRect(at, {110, 53}, 0);
    last.head = Circle{at + ahead(180, 11), 22, 1};
    pred.position = at;
  }
  // What the trackers report is `seen`; false when the target was lost.
  bool tick(const cv::Mat& frame, int i, const Target& seen) {
    pp.push(ParticularPerson::kFrame, Frame{frame, i}).push(ParticularPerson::kTarget, seen)
        .push(ParticularPerson::kBody, model).push(ParticularPerson::kLast, last).push(ParticularPerson::kPrediction, pred).tick();
    const Target* out = pp.last(ParticularPerson::kOut);
    if (!out || !out->present) return false;
    last = *out;
    return true;
  }
};

// The same-clothes walker stands right beside the target, their shirts one blob, and the head
// tracker creeps towards his head 2 px a frame (within head_gate each frame, as heads that nearly
// touch pull a mean-shift window). The coast stays where the target's motion puts it; followed
// step by step, the head carried it off with him.
TEST(ParticularPerson, AHeadTrackerCreepingOffDoesNotDragTheCoast) {
  const cv::Point2f target(360, 240), other(400, 250);
  cv::Mat img = person(target, 180);
  PersonFeed feed("{ window: 4, coast_max: 30 }", img, target);
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(feed.tick(img, i, feed.last));  // alone: its usual size and head offset are learnt
  draw_person(img, other, 180);
  double worst = 0;
  for (int i = 5; i < 23; ++i) {
    Target seen = feed.last;
    seen.head.center = target + ahead(180, 11) + cv::Point2f(2.f * float(i - 4), 0.f);
    ASSERT_TRUE(feed.tick(img, i, seen)) << "frame " << i;
    worst = std::max(worst, double(cv::norm(feed.last.body.center - target)));
  }
  EXPECT_LT(worst, 10);  // the head is believed only within head_gate of the coast (0.08 x 110 px)
  EXPECT_LT(cv::norm(feed.last.body.center - target), 3) << feed.last.body.center;
}

// Someone in other clothes walks over the target and hides half of its shirt for a second. The
// usual size is not learnt down meanwhile: uncovered again, the target is one person, measured
// where it is, not a "merge" coasted on a prediction that is 20 px off.
TEST(ParticularPerson, AShirtHalfHiddenForASecondKeepsItsUsualSize) {
  const cv::Point2f at(320, 240);
  const cv::Mat whole = person(at, 180);
  cv::Mat hidden = whole.clone();
  cv::ellipse(hidden, at + cv::Point2f(-30, 0), cv::Size(40, 40), 0, 0, 360, cv::Scalar(200, 120, 40), cv::FILLED);
  PersonFeed feed("{ window: 4 }", whole, at);
  Target seen = feed.last;  // the trackers stay on it throughout
  for (int i = 0; i < 10; ++i) feed.tick(whole, i, seen);
  for (int i = 10; i < 40; ++i) feed.tick(hidden, i, seen);  // 30 frames: a second at 30 fps
  feed.pred.position = at + cv::Point2f(20, 0), feed.pred.velocity = cv::Point2f(20, 0);  // a coast would go there
  ASSERT_TRUE(feed.tick(whole, 40, seen));
  EXPECT_LT(cv::norm(feed.last.body.center - at), 6) << feed.last.body.center;
}

// A shirt striped across the chest, seen from above: bands of the shirt's colour thinner than
// the opening that keeps arms out. Unclosed they vanish in it and only the head is left to
// label; closed, the shirt is one person again and its shoulder line is measured.
double striped_shirt_angle_error(const std::string& params) {
  const cv::Point2f at(320, 240);
  const double heading = 30, shoulders = 90 - heading;  // the shirt's long axis in the picture
  cv::Mat img(480, 640, CV_8UC3, kFloor);
  cv::Mat shirt(img.size(), CV_8U, cv::Scalar(0)), bands(img.size(), CV_8U, cv::Scalar(0));
  cv::ellipse(shirt, at, cv::Size(55, 26), shoulders, 0, 360, 255, cv::FILLED);
  for (float f = -26; f < 26; f += 12) {  // white bands 6 px wide, along the shoulder line
    const cv::Point2f a = at + ahead(heading, f), b = at + ahead(heading, f + 6), l = ahead(heading + 90, 70);
    const std::vector<cv::Point> band{a - l, a + l, b + l, b - l};
    cv::fillConvexPoly(bands, band, 255);
  }
  img.setTo(kShirt, shirt);
  img.setTo(cv::Scalar(235, 235, 235), shirt & bands);
  cv::circle(img, at + ahead(heading, 11), 22, kHair, cv::FILLED, cv::LINE_AA);
  const BodyRegion model = clothes_model(person(at, heading), at);
  Target t;
  t.present = true;
  t.head = Circle{at + ahead(heading, 11), 22, 1};
  t.body = cv::RotatedRect(at, {110, 53}, float(shoulders + 40));  // the tracker's box, turned off the shoulders
  Harness<ParticularPerson> pp(params);
  pp.push(ParticularPerson::kFrame, Frame{img}).push(ParticularPerson::kTarget, t).push(ParticularPerson::kBody, model).tick();
  const Target* out = pp.last(ParticularPerson::kOut);
  if (!out || !out->present || cv::norm(out->body.center - at) > 10) return 1e9;
  const float long_axis = out->body.size.width >= out->body.size.height ? out->body.angle : out->body.angle + 90;
  return std::abs(std::remainder(double(long_axis) - shoulders, 180.0));
}

TEST(ParticularPerson, AStripedShirtIsOnePersonAndItsShouldersAreMeasured) {
  EXPECT_LT(striped_shirt_angle_error("{}"), 6);
  EXPECT_GT(striped_shirt_angle_error("{ close_gaps: 0 }"), 20) << "the study's mask";
}

// A person at `at` on the plain floor; the target was last seen at `last`, `missing` frames ago.
struct LostScene {
  cv::Mat img;
  BodyRegion model;
  Circles heads;
  Target lost;
};
LostScene lost_scene(cv::Point2f at, cv::Point2f last, int missing) {
  LostScene s{person(at, 0), {}, {}, {}};
  s.model = clothes_model(s.img, at);
  s.heads.items.push_back(Circle{at + ahead(0, 11), 22, 1});
  s.lost.present = false;
  s.lost.missing = missing;
  s.lost.body = cv::RotatedRect(last, {110, 53}, 90);
  return s;
}
// Frames until the redetector finds someone (-1: not within `frames`), and where.
std::pair<int, cv::Point2f> redetect(const LostScene& s, const std::string& params, std::uint64_t seed, int frames) {
  RunInfo info;
  info.seed = seed;
  Harness<PfRedetect> pf(params, info);
  for (int i = 0; i < frames; ++i) {
    pf.push(PfRedetect::kFrame, Frame{s.img, i}).push(PfRedetect::kTarget, s.lost).push(PfRedetect::kBody, s.model)
        .push(PfRedetect::kHeads, s.heads).push(PfRedetect::kLast, s.lost).tick();
    for (const auto& p : pf.node().particles()) EXPECT_TRUE(std::isfinite(p.w));
    if (const Target* out = pf.last(PfRedetect::kOut); out->present) return {i, out->body.center};
  }
  return {-1, {}};
}

TEST(PfRedetect, RefindsTheTargetFromClothesAndHeadAndIsSeeded) {
  const LostScene scene = lost_scene({420, 300}, {380, 280}, 3);  // last seen 45 px away
  const auto a = redetect(scene, "", 7, 10), b = redetect(scene, "", 7, 10);
  ASSERT_GE(a.first, 0) << "not redetected";
  EXPECT_LT(cv::norm(a.second - cv::Point2f(420, 300)), 25);
  EXPECT_EQ(a.second, b.second);  // same seed, same answer
}

// The target left the picture on one side and walks back in far from there: particles
// redrawn anywhere each frame find it; a cloud that only follows its evidence does not.
TEST(PfRedetect, FindsATargetThatComesBackElsewhere) {
  const LostScene scene = lost_scene({560, 420}, {30, 30}, 40);  // left through the top-left corner
  const auto found = redetect(scene, "", 3, 40);
  ASSERT_GE(found.first, 0) << "not found";
  EXPECT_LT(found.first, 20);
  EXPECT_LT(cv::norm(found.second - cv::Point2f(560, 420)), 55) << found.second;  // on the person
  EXPECT_EQ(redetect(scene, "inject: 0", 3, 40).first, -1);
}

// Lost beside a patch of the shirt's own colour with no head on it (a gym floor's clutter:
// course_cluttered_20m, the sluggish drone at 6 m, where the cloud sat between the two for 60
// frames with the walker standing in view): the whole cloud is too spread to confirm, but the
// share of it around the one Hough head is the target.
TEST(PfRedetect, ACloudSplitOverClutterIsConfirmedAtTheHeadHoldingItsShare) {
  LostScene scene = lost_scene({420, 300}, {300, 250}, 3);
  const cv::Scalar shirt = scene.model.mean_bgr;
  cv::ellipse(scene.img, cv::RotatedRect({180, 200}, {110, 53}, 90), shirt, cv::FILLED);
  cv::ellipse(scene.img, cv::RotatedRect({200, 380}, {110, 53}, 0), shirt, cv::FILLED);
  const auto off = redetect(scene, "{ at_head_mass: 0, spread_heads: false, dressed_heads: false }", 7, 15);
  EXPECT_EQ(off.first, -1) << "the whole cloud confirmed at " << off.second << ": the scene no longer splits it";
  const auto on = redetect(scene, "{ at_head_mass: 0.2 }", 7, 15);
  ASSERT_GE(on.first, 0) << "not confirmed at the head";
  EXPECT_LT(cv::norm(on.second - cv::Point2f(420, 300)), 25) << on.second;
}

// Lost on a ground checkered in the shirt's own colour (tune/outdoors_4m_several_r2: the cloud
// kept 300 of 400 particles over 150 px for 80 frames while Hough had the target's head, the
// only one scored like it, under it each frame): the colour cannot place the target, the head
// with clothes-like particles round it does. Not a head on the bare floor.
TEST(PfRedetect, ACloudSpreadOverAShirtColouredGroundIsConfirmedAtTheHead) {
  LostScene scene = lost_scene({420, 300}, {380, 280}, 3);
  const cv::Mat person = scene.img.clone();
  for (int y = 0; y < scene.img.rows; y += 60)
    for (int x = (y / 60 % 2) * 60; x < 320; x += 120)  // the left half
      cv::rectangle(scene.img, cv::Rect(x, y, 60, 60), scene.model.mean_bgr, cv::FILLED);
  const cv::Rect body(340, 230, 160, 140);
  person(body).copyTo(scene.img(body));  // the person and the floor right round him as they were
  const auto off = redetect(scene, "{ spread_heads: false, dressed_heads: false }", 7, 15);
  EXPECT_EQ(off.first, -1) << "confirmed at " << off.second << " without the head: the cloud no longer spreads";
  const auto on = redetect(scene, "", 7, 15);
  ASSERT_GE(on.first, 0) << "not confirmed at the head";
  EXPECT_LT(cv::norm(on.second - (cv::Point2f(420, 300) + ahead(0, 11))), 3) << on.second;
  EXPECT_LT(on.first, 3);
  LostScene bare = scene;
  bare.heads.items[0].center = {580, 70};  // a head candidate on the bare floor, no shirt round it
  EXPECT_EQ(redetect(bare, "", 7, 15).first, -1);
  // A second person in the same clothes, his head a candidate too: which one is the target the
  // heads do not say; the cloud decides, as without spread_heads, when it gathers.
  LostScene two = scene;
  person(body).copyTo(two.img(body + cv::Point(-180, 0)));
  two.heads.items.push_back(Circle{two.heads.items[0].center - cv::Point2f(180, 0), 22, 1});
  EXPECT_EQ(redetect(two, "", 7, 15), redetect(two, "{ spread_heads: false }", 7, 15));
}

// Lost beside a patch of the shirt's colour with no head on it, the person standing further off
// (sim_follow course_sudden_turn, the sluggish drone: Hough had the walker's head for 40 frames
// while the cloud sat on the patch, and the drone flew on): the cloud confirms nowhere, the one head
// wearing the clothes is the target. Not when a second head wears them too.
TEST(PfRedetect, ACloudHeldByClutterIsConfirmedAtTheOneHeadWearingTheClothes) {
  LostScene scene = lost_scene({470, 330}, {160, 150}, 3);  // lost up by the patch
  cv::ellipse(scene.img, cv::RotatedRect({160, 150}, {110, 53}, 90), scene.model.mean_bgr, cv::FILLED);
  const auto off = redetect(scene, "{ dressed_heads: false }", 7, 15);
  EXPECT_EQ(off.first, -1) << "the cloud confirmed at " << off.second << ": the scene no longer holds it on the patch";
  const auto on = redetect(scene, "", 7, 15);
  ASSERT_GE(on.first, 0) << "not confirmed at the head";
  EXPECT_LT(on.first, 3);
  EXPECT_LT(cv::norm(on.second - (cv::Point2f(470, 330) + ahead(0, 11))), 3) << on.second;
  LostScene bare = scene;
  bare.heads.items[0].center = {580, 70};  // a head candidate on the bare floor, no shirt round it
  EXPECT_EQ(redetect(bare, "", 7, 15).first, -1);
  LostScene two = scene;
  const cv::Rect body(400, 260, 150, 140);
  scene.img(body).copyTo(two.img(body + cv::Point(-250, 0)));
  two.heads.items.push_back(Circle{two.heads.items[0].center - cv::Point2f(250, 0), 22, 1});
  EXPECT_EQ(redetect(two, "", 7, 15).first, -1) << "two heads in his clothes: which one is he?";
}

// Two people in the same clothes, the other one in a red cap. The target (black hair) was
// tracked, then lost where the other one walks: the cloud gathers on the other's shirt, and his
// head is not the one the target was tracked with.
TEST(PfRedetect, ACloudOnALookAlikeIsNotConfirmedAtAHeadUnlikeTheTargets) {
  LostScene scene = lost_scene({470, 330}, {170, 150}, 3);
  const cv::Rect body(400, 260, 150, 140);
  scene.img(body).copyTo(scene.img(body - cv::Point(300, 180)));
  const Circle mine = scene.heads.items[0], cap{mine.center - cv::Point2f(300, 180), 22, 1};
  cv::circle(scene.img, cap.center, 22, cv::Scalar(40, 40, 200), cv::FILLED, cv::LINE_AA);
  scene.heads.items.push_back(cap);
  auto run = [&](const std::string& params) -> std::pair<int, cv::Point2f> {
    RunInfo info;
    info.seed = 7;
    Harness<PfRedetect> pf(params, info);
    Target tracked;
    tracked.present = true, tracked.head = mine, tracked.body = cv::RotatedRect({470, 330}, {110, 53}, 90);
    for (int i = 0; i < 5; ++i)  // tracked: its head is learned
      pf.push(PfRedetect::kFrame, Frame{scene.img, i}).push(PfRedetect::kTarget, tracked).push(PfRedetect::kBody, scene.model)
          .push(PfRedetect::kHeads, scene.heads).push(PfRedetect::kLast, tracked).tick();
    for (int i = 0; i < 15; ++i) {
      pf.push(PfRedetect::kFrame, Frame{scene.img, 5 + i}).push(PfRedetect::kTarget, scene.lost).push(PfRedetect::kBody, scene.model)
          .push(PfRedetect::kHeads, scene.heads).push(PfRedetect::kLast, scene.lost).tick();
      if (const Target* out = pf.last(PfRedetect::kOut); out->present) return {i, out->head.center};
    }
    return {-1, {}};
  };
  const auto any = run("{ same_head: 0 }");
  ASSERT_GE(any.first, 0) << "the scene no longer gathers the cloud on the other one";
  EXPECT_LT(cv::norm(any.second - cap.center), 3) << "without the head's colour the cap is taken: " << any.second;
  const auto same = run("{ same_head: 3 }");
  // Either never confirmed (no head like his) or at his own head: never at the cap.
  EXPECT_TRUE(same.first < 0 || cv::norm(same.second - mine.center) < 3) << "confirmed at the cap: " << same.second;
}

// A brown shirt half in shade, half in sun, on grey tiles (tune/outdoors_4m_one_r1: the model's
// BGR spread was 46, so every tile looked as much like the shirt as the shirt did and the cloud
// never gathered; tracked 11 %). The joint colours, learned against those tiles, gather it.
struct ShadedShirt {
  cv::Mat img;
  BodyRegion model;
  Circles heads;
};
ShadedShirt shaded_shirt(cv::Point2f at) {
  ShadedShirt s;
  s.img = cv::Mat(480, 640, CV_8UC3, cv::Scalar(112, 112, 112));
  for (int y = 0; y < s.img.rows; y += 40)
    for (int x = (y / 40 % 2) * 40; x < s.img.cols; x += 80) cv::rectangle(s.img, cv::Rect(x, y, 40, 40), cv::Scalar(96, 104, 100), cv::FILLED);
  const cv::RotatedRect shirt(at, {110, 53}, 90);
  cv::ellipse(s.img, shirt, cv::Scalar(84, 120, 150), cv::FILLED);
  cv::ellipse(s.img, at, cv::Size(53 / 2, 55), 0, 0, 180, cv::Scalar(40, 57, 72), cv::FILLED);  // the shaded half
  cv::circle(s.img, at + cv::Point2f(11, 0), 22, kHair, cv::FILLED, cv::LINE_AA);
  cv::Mat hsv, mask = cv::Mat::zeros(s.img.size(), CV_8U), ring = cv::Mat::zeros(s.img.size(), CV_8U);
  cv::cvtColor(s.img, hsv, cv::COLOR_BGR2HSV);
  cv::ellipse(mask, cv::RotatedRect(at, {100, 45}, 90), cv::Scalar(255), cv::FILLED);
  cv::circle(mask, at + cv::Point2f(11, 0), 24, cv::Scalar(0), cv::FILLED);
  cv::ellipse(ring, cv::RotatedRect(at, {220, 160}, 90), cv::Scalar(255), cv::FILLED);
  cv::ellipse(ring, cv::RotatedRect(at, {130, 75}, 90), cv::Scalar(0), cv::FILLED);
  describe(s.model, s.img, hsv, mask, 0);
  s.model.box = shirt;
  s.model.colours = joint_likelihood(hsv, mask, ring);
  s.heads.items.push_back(Circle{at + cv::Point2f(11, 0), 22, 1});
  return s;
}
// Frames until found (-1: not within `frames`) and where, lost at `last` for 5 frames.
std::pair<int, cv::Point2f> redetect_shirt(const ShadedShirt& s, cv::Point2f last, const std::string& params, int frames) {
  RunInfo info;
  info.seed = 5;
  Harness<PfRedetect> pf(params, info);
  Target lost;
  lost.missing = 5;
  lost.body = cv::RotatedRect(last, {110, 53}, 90);
  for (int i = 0; i < frames; ++i) {
    pf.push(PfRedetect::kFrame, Frame{s.img, i}).push(PfRedetect::kTarget, lost).push(PfRedetect::kBody, s.model)
        .push(PfRedetect::kHeads, s.heads).push(PfRedetect::kLast, lost).tick();
    if (const Target* out = pf.last(PfRedetect::kOut); out->present) return {i, out->body.center};
  }
  return {-1, {}};
}

TEST(PfRedetect, AShirtLearnedHalfInShadeIsFoundOnAFloorOfItsMeanColour) {
  const ShadedShirt s = shaded_shirt({450, 330});
  ASSERT_GT(s.model.sigma_bgr, 35) << "the scene must give the wide BGR model of the data";
  ASSERT_FALSE(s.model.colours.empty());
  // The cloud's own likelihood is what is tested: the heads do not confirm it (dressed_heads: false).
  const auto found = redetect_shirt(s, {400, 300}, "{ at_heads: 0, spread_heads: false, dressed_heads: false }", 30);
  ASSERT_GE(found.first, 0) << "not redetected with the joint colours";
  EXPECT_LT(cv::norm(found.second - cv::Point2f(450, 330)), 25) << found.second;
  EXPECT_EQ(redetect_shirt(s, {400, 300}, "{ at_heads: 0, joint: false, spread_heads: false, dressed_heads: false }", 30).first, -1)
      << "the study's BGR likelihood alone should not gather here";
}

// A person back in the picture far from where he was lost, few particles redrawn each frame:
// those drawn at the Hough heads find him; drawn anywhere, not within the same frames.
TEST(PfRedetect, ParticlesDrawnAtHeadCandidatesFindTheTargetSooner) {
  const LostScene scene = lost_scene({560, 420}, {30, 30}, 40);
  int sooner = 0, never_uniform = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const auto heads = redetect(scene, "{ inject: 0.01, at_heads: 1 }", seed, 12);
    ASSERT_GE(heads.first, 0) << "seed " << seed << ": not found from the head candidates";
    EXPECT_LT(cv::norm(heads.second - cv::Point2f(560, 420)), 55) << heads.second;  // on the person
    const int uniform = redetect(scene, "{ inject: 0.01, at_heads: 0 }", seed, 12).first;
    sooner += uniform < 0 || heads.first < uniform;
    never_uniform += uniform < 0;
  }
  EXPECT_GE(sooner, 9);
  EXPECT_GE(never_uniform, 3) << "drawn anywhere, 4 particles a frame often miss him for 12 frames";
}

// Property: whatever the model, the last position and the picture (NaN, inf, huge, empty
// colours), the particles' weights stay finite in [0, 1] and a redetected target is finite.
TEST(PfRedetect, WeightsNeverNaNWhateverComesIn) {
  std::mt19937 rng(11);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const std::vector<double> odd = {0, -1, 1e30, -1e30, nan, inf, -inf, 5, 320, 1e-30};
  auto pick = [&](double lo, double hi) {
    return rng() % 3 == 0 ? odd[rng() % odd.size()] : std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  cv::Mat noise(240, 320, CV_8UC3);
  cv::randu(noise, 0, 255);
  const std::vector<cv::Mat> frames = {noise, cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0)),
                                       cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(255)), cv::Mat(2, 2, CV_8UC3, cv::Scalar(1, 2, 3))};
  for (int run = 0; run < 30; ++run) {
    RunInfo info;
    info.seed = std::uint64_t(run + 1);
    Harness<PfRedetect> pf("particles: 200", info);
    for (int tick = 0; tick < 15; ++tick) {
      BodyRegion model;
      model.box = cv::RotatedRect({float(pick(0, 320)), float(pick(0, 240))}, {float(pick(0, 120)), float(pick(0, 120))},
                                  float(pick(-180, 180)));
      model.mean_bgr = cv::Scalar(pick(0, 255), pick(0, 255), pick(0, 255));
      model.sigma_bgr = pick(0, 80);
      if (rng() % 2) {  // joint colours of the right shape, holding anything
        const int dims[] = {kJointH, kJointS, kJointV};
        model.colours.create(3, dims, CV_32F);
        for (auto it = model.colours.begin<float>(); it != model.colours.end<float>(); ++it) *it = float(pick(0, 255));
      }
      Target lost, last;
      lost.missing = tick + 1;
      last.body = cv::RotatedRect({float(pick(0, 320)), float(pick(0, 240))}, {40, 20}, 0);
      Circles heads;
      heads.items.push_back(Circle{{float(pick(0, 320)), float(pick(0, 240))}, float(pick(5, 30)), 1});
      pf.push(PfRedetect::kFrame, Frame{frames[rng() % frames.size()]}).push(PfRedetect::kTarget, lost)
          .push(PfRedetect::kBody, model).push(PfRedetect::kHeads, heads).push(PfRedetect::kLast, last).tick();
      for (const auto& p : pf.node().particles())
        ASSERT_TRUE(std::isfinite(p.w) && p.w >= 0 && p.w <= 1) << "run " << run << " tick " << tick << " w " << p.w;
      const Target* out = pf.last(PfRedetect::kOut);
      ASSERT_NE(out, nullptr);
      if (out->present) {
        EXPECT_TRUE(std::isfinite(out->body.center.x) && std::isfinite(out->body.center.y));
        EXPECT_TRUE(std::isfinite(out->head.center.x) && std::isfinite(out->head.center.y));
      }
    }
  }
  // A frame that is not 8-bit BGR is refused by name, not read past its end.
  Harness<PfRedetect> pf;
  Target lost;
  EXPECT_THROW(pf.push(PfRedetect::kFrame, Frame{cv::Mat(240, 320, CV_8UC1, cv::Scalar(0))}).push(PfRedetect::kTarget, lost)
                   .push(PfRedetect::kBody, BodyRegion{}).tick(),
               Error);
}

// On a stretched picture the walking direction is across the shoulders on the ground: a
// diagonal walker's picture normal is off by up to 8 degrees, the ground's is not.
TEST(Direction, OnAStretchedPictureAcrossTheShouldersOnTheGround) {
  const double a = 0.75;
  double worst_square = 0;
  for (double heading : {20.0, 45.0, 70.0, 135.0, 250.0, 315.0}) {  // on the ground, counter-clockwise
    const double h = heading * CV_PI / 180;
    const cv::Point2d forward(std::cos(h), -std::sin(h) * a);  // in the picture, y down
    const double truth = wrap360(std::atan2(-forward.y, forward.x) * 180 / CV_PI);
    const double shoulders = std::atan2(-std::cos(h) * a, -std::sin(h)) * 180 / CV_PI;
    const cv::Point2f c(320, 180);
    const cv::RotatedRect body(c, image_size({76, 27}, shoulders, a), float(shoulders));
    const cv::Point2f head = c + cv::Point2f(float(11 * forward.x), float(11 * forward.y));
    EXPECT_LT(angle_between(walking_direction(body, head, 1.5, 1.15, -1, a), truth), 1) << heading;
    worst_square = std::max(worst_square, angle_between(walking_direction(body, head, 1.5, 1.15, -1), truth));
  }
  EXPECT_GT(worst_square, 5) << "the picture's own normal";
}

TEST(Direction, PerpendicularToTheShouldersTowardsTheHead) {
  for (double heading : {0.0, 45.0, 90.0, 170.0, 260.0, 315.0}) {
    const double a = heading * CV_PI / 180;
    const cv::Point2f c(300, 240), fwd(float(std::cos(a)), float(-std::sin(a)));
    // OpenCV angle: the shoulder line is perpendicular to the heading.
    const cv::RotatedRect body(c, cv::Size2f(110, 53), float(-heading + 90));
    const double d = walking_direction(body, c + fwd * 11, 1.5, 1.15, -1);
    double err = std::fmod(std::abs(d - heading), 360.0);
    EXPECT_LT(std::min(err, 360 - err), 0.5) << heading;
  }
  // A square box has no shoulder line: ambiguous.
  EXPECT_LT(walking_direction(cv::RotatedRect({0, 0}, {50, 50}, 0), {10, 0}, 1.5, 1.15, -1), 0);
}

// Property: whatever the boxes, heads and drone motion (NaN, inf, huge), a reported
// direction is in [0, 360).
// Mid-stride the shoulders are turned 10 degrees off the walking direction while the head
// is still straight ahead of them: the head vector pulls the answer back by its weight.
TEST(Direction, HeadVectorCorrectsTheShouldersSwing) {
  const double heading = 60, swing = 10;
  const double a = heading * CV_PI / 180;
  const cv::Point2f c(300, 240), fwd(float(std::cos(a)), float(-std::sin(a)));
  Target t;
  t.present = true;
  t.body = cv::RotatedRect(c, cv::Size2f(110, 53), float(-(heading + swing) + 90));
  t.head.center = c + fwd * 11;
  auto error = [&](const std::string& params) {
    Harness<Direction> d(params);
    d.push(Direction::kTarget, t).tick();
    return std::abs(d.last(Direction::kOut)->direction_deg - heading);
  };
  EXPECT_NEAR(error("{ head_weight: 0 }"), swing, 0.5);  // the study's: the shoulders' normal
  EXPECT_NEAR(error("{ head_weight: 0.5 }"), swing / 2, 0.5);
  EXPECT_LT(error("{ head_weight: 1 }"), 0.5);
}

TEST(Direction, AlwaysInZeroTo360WhateverComesIn) {
  std::mt19937 rng(5);
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const std::vector<float> odd = {0, -1, 1e30f, -1e30f, nan, inf, -inf, 1e-30f, 720, -720};
  auto pick = [&](float lo, float hi) {
    return rng() % 3 == 0 ? odd[rng() % odd.size()] : std::uniform_real_distribution<float>(lo, hi)(rng);
  };
  Harness<Direction> dir("motion_weight: 0.5");
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(90, 90, 90));
  for (int i = 0; i < 3000; ++i) {
    Target t;
    t.present = rng() % 5 != 0;
    t.body = cv::RotatedRect({pick(0, 320), pick(0, 240)}, {pick(0, 150), pick(0, 150)}, pick(-360, 360));
    t.head = Circle{{pick(0, 320), pick(0, 240)}, pick(0, 40), 1};
    t.direction_deg = pick(-1000, 1000);
    DroneState s;
    s.flying = true;
    s.altitude_m = pick(0, 5), s.vx_mps = pick(-3, 3), s.vy_mps = pick(-3, 3), s.yaw_deg = pick(-400, 400);
    dir.push(Direction::kTarget, t).push(Direction::kFrame, Frame{img, i, i / 30.0}).push(Direction::kState, s).tick();
    const Target* out = dir.last(Direction::kOut);
    ASSERT_NE(out, nullptr);
    if (out->present) {
      ASSERT_TRUE(out->direction_deg >= 0 && out->direction_deg < 360) << i << ": " << out->direction_deg;
    }
  }
}

TEST(Direction, MotionPicksTheSideAndUndoesTheDronesOwnMotion) {
  // The head test says 270 (wrong side); the motion says 90.
  EXPECT_NEAR(fuse_directions(270, 90, 0.3), 90, 1e-9);
  EXPECT_NEAR(fuse_directions(80, 100, 0.5), 90, 1e-9);
  EXPECT_NEAR(fuse_directions(350, 10, 0.5), 0, 1e-9);  // across 0
  EXPECT_EQ(fuse_directions(-1, 42, 0.3), 42);
  EXPECT_EQ(fuse_directions(42, -1, 0.3), 42);
  EXPECT_EQ(fuse_directions(270, 90, 0), 270);  // the study alone

  // A person walking up the ground (+y world = up the image at yaw 0 = forward) at 1 m/s
  // while the drone flies forward at 1 m/s: in the image the person stands still and the
  // shoulder box has no usable axis. Only the drone's velocity tells the motion.
  Harness<Direction> h("motion_weight: 1");
  DroneState s;
  s.altitude_m = 3, s.vx_mps = 1, s.flying = true;
  Target t;
  t.present = true;
  t.body = cv::RotatedRect({320, 240}, {60, 60}, 0);  // square: the shape is ambiguous
  t.head = Circle{{320, 240}, 20, 1};
  for (int i = 0; i < 10; ++i) {
    Frame f{cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0)), i, i / 30.0};
    h.push(Direction::kTarget, t).push(Direction::kFrame, f).push(Direction::kState, s).tick();
  }
  EXPECT_NEAR(h.last(Direction::kOut)->direction_deg, 90, 1);
  // Hovering, the same still image means a person standing: no direction from motion.
  Harness<Direction> still("motion_weight: 1");
  s.vx_mps = 0;
  for (int i = 0; i < 10; ++i) {
    Frame f{cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0)), i, i / 30.0};
    still.push(Direction::kTarget, t).push(Direction::kFrame, f).push(Direction::kState, s).tick();
  }
  EXPECT_EQ(still.last(Direction::kOut)->direction_deg, 0);  // never measured
}

TEST(Direction, AShoulderLineThatSwingsWithTheStrideGivesWayToTheMotion) {
  // Walking right (0 deg) under a hovering drone, 4 px/frame; the measured shoulder line
  // swings +-60 deg with a 40-frame stride (a backpack or bare arms in the clothes mask).
  auto worst_error = [](const char* params) {
    Harness<Direction> h(params);
    DroneState s;
    s.altitude_m = 3, s.flying = true;
    double worst = 0;
    for (int i = 0; i < 120; ++i) {
      Target t;
      t.present = true;
      const float x = 100.f + 4.f * float(i);
      t.body = cv::RotatedRect({x, 240}, {60, 30}, float(90 + 60 * std::sin(2 * CV_PI * i / 40)));
      t.head = Circle{{x + 6, 240}, 15, 1};
      Frame f{cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0)), i, i / 30.0};
      h.push(Direction::kTarget, t).push(Direction::kFrame, f).push(Direction::kState, s).tick();
      if (i >= 60) worst = std::max(worst, angle_between(h.last(Direction::kOut)->direction_deg, 0));
    }
    return worst;
  };
  EXPECT_LT(worst_error("{}"), 5);
  EXPECT_GT(worst_error("{ adaptive: false }"), 15);  // the fixed weight follows the swing
  EXPECT_GT(worst_error("{ motion_weight: 0 }"), 40);  // the study's shape alone, adaptive or not
}

// A third-party source may hand over a frame of no size: every node either skips it or
// refuses it with a skygraph::Error (a clear message), never crashes or throws OpenCV's.
TEST(VisionNodes, ZeroSizeFrameIsSkippedOrRefusedClearly) {
  const cv::Point2f at(320, 240);
  const BodyRegion model = clothes_model(person(at, 0), at);
  Target t;
  t.present = true;
  t.body = cv::RotatedRect(at, {110, 53}, 90);
  t.head.center = at + ahead(0, 11);
  Circles heads;
  heads.items.push_back(Circle{t.head.center, 22, 1});
  DroneState state;
  state.altitude_m = 3;
  const Frame empty{cv::Mat(), 0};
  // Refused: the message says it is the frame; skipped: nothing is claimed from it (no target
  // present, no circle found).
  auto survives = [](const char* name, auto&& run) {
    try {
      run();
    } catch (const skygraph::Error& e) {
      EXPECT_NE(std::string(e.what()).find("frame"), std::string::npos) << name << " refused it unclearly: " << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << name << ": " << e.what();
    }
  };
  survives("hough_head", [&] {
    Harness<HoughHeadDetector> h;
    h.push(HoughHeadDetector::kFrame, empty).push(HoughHeadDetector::kState, state).tick();
    if (const Circles* c = h.last(HoughHeadDetector::kHeads)) { EXPECT_TRUE(c->items.empty()) << "heads found in no picture"; }
  });
  survives("acm_clothes", [&] {
    Harness<AcmClothes> a;
    a.push(AcmClothes::kFrame, empty).push(AcmClothes::kHeads, heads).push(AcmClothes::kState, state).tick();
    EXPECT_EQ(a.last(AcmClothes::kBody), nullptr) << "a clothes model taken from no picture";
  });
  survives("meanshift", [&] {
    Harness<MeanShiftTracker> m("{ part: body }");
    m.push(MeanShiftTracker::kFrame, Frame{person(at, 0)}).push(MeanShiftTracker::kInit, model).tick();
    m.push(MeanShiftTracker::kFrame, empty).tick();
  });
  survives("existence", [&] {
    BodyRegion head = model;
    head.channel = 2;
    Harness<Existence> e;
    e.push(Existence::kFrame, empty).push(Existence::kHead, head).push(Existence::kBody, model).tick();
    if (const Target* out = e.last(Existence::kTarget)) { EXPECT_FALSE(out->present) << "present in no picture"; }
  });
  survives("particular_person", [&] {
    Harness<ParticularPerson>().push(ParticularPerson::kFrame, empty).push(ParticularPerson::kTarget, t)
        .push(ParticularPerson::kBody, model).push(ParticularPerson::kLast, t).tick();
  });
  survives("pf_redetect", [&] {
    Target lost = t;
    lost.present = false;
    lost.missing = 3;
    Harness<PfRedetect>().push(PfRedetect::kFrame, empty).push(PfRedetect::kTarget, lost).push(PfRedetect::kBody, model)
        .push(PfRedetect::kHeads, heads).push(PfRedetect::kLast, t).tick();
  });
  survives("direction", [&] {
    Harness<Direction>().push(Direction::kTarget, t).push(Direction::kFrame, empty).push(Direction::kState, state).tick();
  });
}

TEST(CapModel, LearnsSavesAndLoadsAndRefusesOtherFiles) {
  const auto d = std::filesystem::temp_directory_path() / ("skygraph_cap_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  std::vector<std::filesystem::path> refs;
  for (int i = 0; i < 3; ++i) {
    cv::Mat img(80, 80, CV_8UC3, cv::Scalar(120, 120, 120));
    cv::circle(img, {40, 40}, 30, cv::Scalar(40, 200 - i * 5, 230), cv::FILLED);  // a yellow cap
    refs.push_back(d / ("cap" + std::to_string(i) + ".png"));
    cv::imwrite(refs.back().string(), img);
  }
  const CapModel m = learn_cap_model(refs);
  EXPECT_EQ(m.channel, 0);
  save_cap_model(m, d / "cap.yaml");
  const CapModel back = load_cap_model(d / "cap.yaml");
  EXPECT_EQ(cv::norm(back.histogram, m.histogram, cv::NORM_INF), 0);
  std::ofstream(d / "junk.yaml") << "hello: world\n";
  try {
    load_cap_model(d / "junk.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("junk.yaml:1: not a cap model"), std::string::npos) << e.what();
  }
  // A damaged model names the line: here a histogram cut to 3 bins on line 5.
  std::ofstream(d / "cut.yaml") << "%YAML:1.0\n---\nskygraph_cap_model: 1\nchannel: hue\nhistogram: !!opencv-matrix\n"
                                   "   rows: 3\n   cols: 1\n   dt: f\n   data: [ 1., 2., 3. ]\n";
  try {
    load_cap_model(d / "cut.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.yaml:5: histogram: expected 30 float bins"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_cap_model(d / "missing.yaml"), Error);
  std::filesystem::remove_all(d);
}

}  // namespace
}  // namespace skygraph::vision
