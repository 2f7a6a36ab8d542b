// Rendering speed of the simulated world, one core, 640x480: step + render +
// ground truth per frame, over whole scenarios (chunk generation included).
// Goal: >= 300 frames/s. Run: build/bin/sim_bench
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include <filesystem>

#include "world.hpp"

namespace {

using namespace skygraph::sim;
const std::filesystem::path kScenarios = std::filesystem::path(SKYGRAPH_SOURCE_DIR) / "graphs" / "scenarios";

void Render(benchmark::State& state, const std::string& scenario) {
  cv::setNumThreads(1);
  const Scenario s = load_scenario(kScenarios / scenario);
  std::int64_t frames = 0;
  for (auto _ : state) {
    state.PauseTiming();
    World w(s);
    state.ResumeTiming();
    for (int i = 0; i < s.frames; ++i) {
      if (i) w.step();
      cv::Mat img = w.render();
      auto truth = w.truth();
      benchmark::DoNotOptimize(img.data);
      benchmark::DoNotOptimize(truth.people.data());
    }
    frames += s.frames;
  }
  state.counters["frames_per_s"] = benchmark::Counter(double(frames), benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(Render, simple_3m_one, std::string("simple_3m_one.yaml"))->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(Render, cluttered_3m_several, std::string("cluttered_3m_several.yaml"))->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(Render, outdoors_4m_several, std::string("outdoors_4m_several.yaml"))->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK_CAPTURE(Render, course_cluttered_50m, std::string("course_cluttered_50m.yaml"))->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
