// Cost of one simulated-device period and of the model calls a computed-torque controller makes
// per tick, against the serial PHANToM Omni as the baseline, in the same invocation:
//
//   device_step/phantom_omni      SimulatedRobot::step, 1 ms, 1 RK4 substep (the baseline)
//   device_step/spm4b             Spm4bDevice::step, 1 ms (RK4 + Newton re-solve at every stage and
//                                 the step, singularity measure by SVD): the 4B-SPM plant's period cost
//   model_ct/phantom_omni|spm4b   mass_matrix + coriolis_matrix + gravity at a moving posture: the
//                                 computed-torque controller's model cost per tick
//
// Both run near theta = 0 under a small oscillating torque. After Google Benchmark's table the
// program prints the ratios spm4b / phantom_omni and the share of a 1 ms period.
// Run: build/bin/device_benchmark [--benchmark_min_time=0.5s]
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "robots/robot_model.hpp"
#include "robots/simulated_device.hpp"

namespace {

using teleop::JointVector;

std::map<std::string, double> g_ns;  // benchmark name -> ns per iteration

JointVector torque(int k, double amplitude) {
  JointVector tau(3);
  const double s = std::sin(1e-3 * k);
  tau << amplitude * s, -amplitude * s, 0.5 * amplitude * s;
  return tau;
}

void device_step(benchmark::State& state, const char* model_name, double amplitude) {
  const auto model = teleop::robots::make_robot_model(model_name);
  auto device = teleop::robots::make_simulated_device(*model, {});
  int k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(device->step(torque(k++, amplitude), 1e-3, 1));
    if (k % 4000 == 0) device->set_state(JointVector::Zero(3), JointVector::Zero(3));  // stay near home
  }
}

void model_ct(benchmark::State& state, const char* model_name) {
  const auto model = teleop::robots::make_robot_model(model_name);
  JointVector q(3), dq(3);
  int k = 0;
  for (auto _ : state) {
    const double s = 0.2 * std::sin(1e-3 * k++);
    q << s, -s, 0.5 * s;
    dq << 0.2, -0.2, 0.1;
    benchmark::DoNotOptimize(model->mass_matrix(q).sum() + (model->coriolis_matrix(q, dq) * dq).sum() +
                             model->gravity(q).sum());
  }
}

class Collect : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) g_ns[r.benchmark_name()] = r.GetAdjustedRealTime();
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

// Torque amplitudes move each device by about 0.1 rad: 0.01 N m on the Omni, 0.3 N m on the 4B-SPM.
BENCHMARK_CAPTURE(device_step, phantom_omni, "phantom_omni", 0.01);
BENCHMARK_CAPTURE(device_step, spm4b, "spm4b", 0.3);
BENCHMARK_CAPTURE(model_ct, phantom_omni, "phantom_omni");
BENCHMARK_CAPTURE(model_ct, spm4b, "spm4b");

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  Collect reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  auto ratio = [](const char* what) {
    const std::string a = std::string(what) + "/phantom_omni", b = std::string(what) + "/spm4b";
    if (!g_ns.count(a) || !g_ns.count(b)) return;
    std::printf("%-12s phantom_omni %9.1f ns  spm4b %9.1f ns  ratio %6.1f  spm4b share of a 1 ms period %5.2f %%\n",
                what, g_ns[a], g_ns[b], g_ns[b] / g_ns[a], g_ns[b] / 1e6 * 100);
  };
  ratio("device_step");
  ratio("model_ct");
  return 0;
}
