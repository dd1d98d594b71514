// Cost of one predictor tick (predict + commit) for h = 5 ms and h = 500 ms at Ts = 1 ms, in the
// incremental modes and the forward-integration mode, and the ratio cost(500 ms) / cost(5 ms).
// The incremental modes should give a ratio close to 1; forward integration grows with n.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "control/predictor.hpp"
#include "robots/robot_model.hpp"

namespace {

using teleop::JointVector;
using teleop::control::JointState;
using teleop::control::KrsticPredictor;
using teleop::control::PredictorConfig;
using teleop::control::PredictorMode;

void BM_PredictorTick(benchmark::State& st, PredictorMode mode, double h) {
  const auto model = teleop::robots::make_robot_model("phantom_omni");
  PredictorConfig c;
  c.sample_time_s = 1e-3;
  c.horizon_s = h;
  c.max_horizon_s = 1.0;
  c.mode = mode;
  KrsticPredictor p(*model, c);
  JointVector q0(3);
  q0 << 0.0, 0.1, 0.0;
  p.reset(model->gravity(q0));
  JointState x{q0, JointVector::Zero(3)};
  int64_t k = 0;
  for (auto _ : st) {
    // A slowly moving measured state and input, so nothing is constant-folded.
    const double t = 1e-3 * static_cast<double>(k++);
    x.q(0) = 0.1 * std::sin(t);
    x.dq(0) = 0.1 * std::cos(t);
    const JointState rho = p.predict(x);
    JointVector u = model->gravity(rho.q);
    u(0) += 1e-3 * std::sin(3 * t);
    p.commit_input(u);
    benchmark::DoNotOptimize(rho);
  }
  st.SetItemsProcessed(st.iterations());
}

/// Console output plus a record of ns per tick, for the ratio table printed at the end.
class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& r : runs) {
      if (r.run_type != Run::RT_Iteration) continue;
      ns_per_tick[r.benchmark_name()] = r.real_accumulated_time * 1e9 / static_cast<double>(r.iterations);
    }
  }
  std::map<std::string, double> ns_per_tick;
};

}  // namespace

int main(int argc, char** argv) {
  const std::pair<const char*, PredictorMode> modes[] = {
      {"incremental_rectangle", PredictorMode::incremental_rectangle},
      {"incremental_trapezoid", PredictorMode::incremental_trapezoid},
      {"forward_integration", PredictorMode::forward_integration},
      {"forward_amortized", PredictorMode::forward_amortized}};
  for (const auto& [name, mode] : modes) {
    for (const double h : {0.005, 0.5}) {
      const std::string bm = std::string("predictor_tick/") + name + "/h_ms:" + std::to_string(int(h * 1e3));
      benchmark::RegisterBenchmark(bm.c_str(), BM_PredictorTick, mode, h)->Unit(benchmark::kNanosecond);
    }
  }
  benchmark::Initialize(&argc, argv);
  RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\nPredictor cost per tick (predict + commit, PHANToM Omni model, Ts = 1 ms):\n");
  std::printf("%-24s %14s %14s %10s\n", "mode", "h = 5 ms [ns]", "h = 500 ms [ns]", "ratio");
  for (const auto& [name, mode] : modes) {
    const std::string base = std::string("predictor_tick/") + name + "/h_ms:";
    const auto a = reporter.ns_per_tick.find(base + "5"), b = reporter.ns_per_tick.find(base + "500");
    if (a == reporter.ns_per_tick.end() || b == reporter.ns_per_tick.end()) continue;
    std::printf("%-24s %14.1f %14.1f %10.2f\n", name, a->second, b->second, b->second / a->second);
  }
  benchmark::Shutdown();
  return 0;
}
