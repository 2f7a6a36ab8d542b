// Per-frame cost of the study's chain on recorded frames (rendered once, before
// timing), one core, 640x480. Two figures, as the issue asks:
//   TrackingFrame    — a frame while tracking: Hough near the prediction, two Mean
//                      Shift trackers, existence, particular person, direction
//                      (the Kalman is ~10 us). Goal: <= 2 ms median.
//   RedetectionFrame — a frame while lost: full-frame Hough + the particle filter.
//                      Goal: <= 8 ms median.
// Run: build/bin/vision_bench
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include <skygraph/harness.hpp>

#include <algorithm>
#include <filesystem>

#include "../sim/world.hpp"
#include "acm_clothes.hpp"
#include "direction.hpp"
#include "existence.hpp"
#include "hough_head.hpp"
#include "meanshift.hpp"
#include "particular_person.hpp"
#include "pf_redetect.hpp"

namespace {

using namespace skygraph;
const std::filesystem::path kScenarios = std::filesystem::path(SKYGRAPH_SOURCE_DIR) / "graphs" / "scenarios";

struct Recorded {
  std::vector<Frame> frames;
  std::vector<GroundTruth> truth;
};

const Recorded& recorded(const std::string& scenario) {
  static std::map<std::string, Recorded> cache;
  auto& r = cache[scenario];
  if (r.frames.empty()) {
    sim::World w(sim::load_scenario(kScenarios / scenario));
    for (int i = 0; i < 300; ++i) {
      if (i) w.step();
      r.frames.push_back(Frame{w.render(), i, i / 30.0});
      r.truth.push_back(w.truth());
    }
  }
  return r;
}

Target truth_target(const GroundTruth& g) {
  Target t;
  for (const auto& p : g.people)
    if (p.is_target) t.present = true, t.head = p.head, t.body = p.body, t.direction_deg = p.direction_deg;
  return t;
}

double median_ms(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Per-node milliseconds of one frame, kept only when the frame counts: the medians say
// which node the frame's time goes to.
struct NodeTimes {
  std::map<std::string, double> frame;
  std::map<std::string, std::vector<double>> kept;
  template <class Tick>
  void time(const std::string& node, Tick&& tick) {
    const auto t0 = std::chrono::steady_clock::now();
    tick();
    frame[node] += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  void keep(bool counts) {
    if (counts)
      for (const auto& [node, ms] : frame) kept[node].push_back(ms);
    frame.clear();
  }
  void report(benchmark::State& state) const {
    for (const auto& [node, ms] : kept) state.counters[node + "_ms"] = median_ms(ms);
  }
};

void TrackingFrame(benchmark::State& state, const std::string& scenario) {
  cv::setNumThreads(1);
  const Recorded& rec = recorded(scenario);
  std::vector<double> ms;
  NodeTimes nodes;
  for (auto _ : state) {
    Harness<vision::HoughHeadDetector> heads;
    Harness<vision::AcmClothes> acm;
    Harness<vision::MeanShiftTracker> head("{ part: head }"), body("{ part: body }");
    Harness<vision::Existence> exist;
    Harness<vision::ParticularPerson> person;
    Harness<vision::Direction> direction;
    Target last = truth_target(rec.truth[0]);
    for (size_t i = 0; i < rec.frames.size(); ++i) {
      const Frame& f = rec.frames[i];
      const auto t0 = std::chrono::steady_clock::now();
      Prediction p;
      p.position = last.head.center;
      // The final target @-1 as the graph wires it: the detector's scale is locked on it.
      heads.push(vision::HoughHeadDetector::kFrame, f).push(vision::HoughHeadDetector::kAround, p)
          .push(vision::HoughHeadDetector::kTarget, last);
      nodes.time("heads", [&] { heads.tick(); });
      if (i == 0) {
        acm.push(vision::AcmClothes::kFrame, f).push(vision::AcmClothes::kHeads, *heads.last(vision::HoughHeadDetector::kHeads)).tick();
        if (!acm.last(vision::AcmClothes::kBody)) {
          state.SkipWithError("no acquisition");
          return;
        }
        head.push(vision::MeanShiftTracker::kInit, *acm.last(vision::AcmClothes::kHead));
        body.push(vision::MeanShiftTracker::kInit, *acm.last(vision::AcmClothes::kBody));
      }
      head.push(vision::MeanShiftTracker::kFrame, f).push(vision::MeanShiftTracker::kRecenter, last)
          .push(vision::MeanShiftTracker::kDetections, *heads.last(vision::HoughHeadDetector::kHeads));
      nodes.time("head_tracker", [&] { head.tick(); });
      body.push(vision::MeanShiftTracker::kFrame, f).push(vision::MeanShiftTracker::kRecenter, last);
      nodes.time("body_tracker", [&] { body.tick(); });
      const BodyRegion& hr = *head.last(vision::MeanShiftTracker::kRegion);
      const BodyRegion& br = *body.last(vision::MeanShiftTracker::kRegion);
      exist.push(vision::Existence::kFrame, f).push(vision::Existence::kHead, hr).push(vision::Existence::kBody, br);
      nodes.time("existence", [&] { exist.tick(); });
      Prediction where;
      where.position = last.body.center;
      person.push(vision::ParticularPerson::kFrame, f).push(vision::ParticularPerson::kTarget, *exist.last(vision::Existence::kTarget))
          .push(vision::ParticularPerson::kBody, br).push(vision::ParticularPerson::kLast, last)
          .push(vision::ParticularPerson::kPrediction, where);
      nodes.time("person", [&] { person.tick(); });
      direction.push(vision::Direction::kTarget, *person.last(vision::ParticularPerson::kOut));
      nodes.time("direction", [&] { direction.tick(); });
      const auto t1 = std::chrono::steady_clock::now();
      const Target& out = *direction.last(vision::Direction::kOut);
      // Only frames that really tracked count: a lost target skips most of the work.
      const GroundTruth& g = rec.truth[i];
      const bool on_target = out.present && std::any_of(g.people.begin(), g.people.end(), [&](const PersonTruth& p) {
        return p.is_target && cv::norm(p.head.center - out.head.center) <= p.head.radius;
      });
      if (i > 0 && on_target) ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      nodes.keep(i > 0 && on_target);
      if (out.present) last = out;
    }
  }
  if (ms.empty()) return state.SkipWithError("the target was never tracked");
  state.counters["median_ms"] = median_ms(ms);
  state.counters["tracked_frames"] = double(ms.size());
  nodes.report(state);
}

void RedetectionFrame(benchmark::State& state, const std::string& scenario) {
  cv::setNumThreads(1);
  const Recorded& rec = recorded(scenario);
  std::vector<double> ms;
  NodeTimes nodes;
  for (auto _ : state) {
    Harness<vision::HoughHeadDetector> heads;
    Harness<vision::AcmClothes> acm;
    Harness<vision::PfRedetect> pf;
    // Acquire as the graph does: frame after frame until the clothes are found (the outline
    // may not converge on the first).
    size_t first = 0;
    for (; first < 30 && !acm.last(vision::AcmClothes::kBody); ++first) {
      heads.push(vision::HoughHeadDetector::kFrame, rec.frames[first]).tick();
      acm.push(vision::AcmClothes::kFrame, rec.frames[first]).push(vision::AcmClothes::kHeads, *heads.last(vision::HoughHeadDetector::kHeads)).tick();
    }
    if (!acm.last(vision::AcmClothes::kBody)) return state.SkipWithError("no acquisition in 30 frames");
    const BodyRegion model = *acm.last(vision::AcmClothes::kBody);
    // The target was confirmed before it was lost: the detector's scale is locked on it.
    heads.push(vision::HoughHeadDetector::kFrame, rec.frames[first]).push(vision::HoughHeadDetector::kTarget, truth_target(rec.truth[first])).tick();
    for (size_t i = first + 1; i < rec.frames.size(); ++i) {
      Target lost = truth_target(rec.truth[i]);
      lost.present = false;
      lost.missing = 5;
      lost.body.center += cv::Point2f(60, 40);  // last seen elsewhere
      const auto t0 = std::chrono::steady_clock::now();
      heads.push(vision::HoughHeadDetector::kFrame, rec.frames[i]).push(vision::HoughHeadDetector::kTarget, lost);  // full frame: no prediction
      nodes.time("heads", [&] { heads.tick(); });
      pf.push(vision::PfRedetect::kFrame, rec.frames[i]).push(vision::PfRedetect::kTarget, lost)
          .push(vision::PfRedetect::kBody, model).push(vision::PfRedetect::kHeads, *heads.last(vision::HoughHeadDetector::kHeads))
          .push(vision::PfRedetect::kLast, lost);
      nodes.time("redetect", [&] { pf.tick(); });
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      nodes.keep(true);
    }
  }
  state.counters["median_ms"] = median_ms(ms);
  nodes.report(state);
}

BENCHMARK_CAPTURE(TrackingFrame, simple_3m_one, std::string("simple_3m_one.yaml"))->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(TrackingFrame, cluttered_3m_several, std::string("cluttered_3m_several.yaml"))->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(TrackingFrame, outdoors_3m_one, std::string("outdoors_3m_one.yaml"))->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(RedetectionFrame, simple_3m_one, std::string("simple_3m_one.yaml"))->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(RedetectionFrame, cluttered_3m_several, std::string("cluttered_3m_several.yaml"))->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(RedetectionFrame, outdoors_3m_one, std::string("outdoors_3m_one.yaml"))->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
