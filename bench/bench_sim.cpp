// Simulation speed: simulated seconds per wall-clock second, one core, iiwa 14 at 1 kHz physics,
// with contacts. Run: build/bin/proprio_bench_sim
#include <benchmark/benchmark.h>

#include "proprio/sim/simulator.h"

namespace {

using namespace proprio;

void BM_Simulate(benchmark::State& state, const char* scenario) {
  static const RobotModel model = RobotModel::load("iiwa14");
  SimulationOptions o;
  o.scenario = scenario;
  o.duration_s = 20.0;
  o.output_rate_hz = 100.0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    o.seed = seed++;
    benchmark::DoNotOptimize(simulate(model, "iiwa14", o).samples.data());
  }
  // Real-time factor: simulated seconds per second of (CPU) time.
  state.counters["x_real_time"] = benchmark::Counter(
      o.duration_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_Simulate, free, "free")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Simulate, mixed, "mixed")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Simulate, hard_static, "hard_static")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Simulate, static_load, "static_load")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
