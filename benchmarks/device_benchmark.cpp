// Cost of the simulated plant and of the model calls the control laws make, per robot:
//
//   device_step/<robot>   SimulatedDevice::step over one 1 ms plant period exactly as the plant
//                         service runs it: make_simulated_device with the robot's nominal friction,
//                         1 RK4 substep (PlantSettings::substeps default), end stops on; for the
//                         4B-SPM the closed-chain simulator: Runge-Kutta-Nystrom whose stage 1
//                         reuses the last step's new posture, one Newton solve (from the first-order
//                         predictor) + reduced dynamics on its converged legs for the shared stage
//                         2-3 posture and the new one (stage 4), det A sign and the bound 1/(|A|_F |A^-1|_F) at
//                         every step, the SVD of A only where that bound is below the threshold
//   plant_tick/<robot>    the same step plus the state the plant service reads back every period
//                         (q, dq, tip position and velocity from the step's posture terms, and
//                         singularity_measure(): for the 4B-SPM the bound above, not an SVD)
//   model_id/<robot>      inverse_dynamics(q, dq, v): the computed-torque law's model call per tick
//   model_fd/<robot>      forward_dynamics(q, dq, tau): one RK4 stage of a plant or predictor step
//   model_matrices/<robot> mass_matrix + coriolis_matrix * dq + gravity (the matrices themselves)
//
// Each runs near the home posture under gravity hold plus a small oscillating torque. The table
// after Google Benchmark's gives the real-time factor of each plant: simulated time per CPU time,
// 1 ms / device_step (target: >= 1000, i.e. 1 s of plant in <= 1 ms).
//
//   build/bin/device_benchmark [--quick] [--json FILE] [Google Benchmark flags]
//
// --quick: min_time 0.02 s (smoke test; figures noisy). Google Benchmark's flags still work.
// JSON written by --json FILE (times in ns of CPU time per call):
//   {"plant": {"<robot>": {"step_ns": .., "tick_ns": .., "realtime_factor": ..}, ...},
//    "model": {"<robot>": {"inverse_dynamics_ns": .., "forward_dynamics_ns": .., "matrices_ns": ..}, ...},
//    "targets": {"realtime_factor_min": 1000, "<robot>_met": bool, ...},
//    "quick": bool}
// <robot> is phantom_premium, phantom_omni, spm4b. Exit status 1 if a benchmark did not run, a
// device faulted during its benchmark (its steps would be no-ops) or the JSON file cannot be
// written, 2 on a bad flag.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "robots/friction.hpp"
#include "bench_cli.hpp"
#include "robots/robot_model.hpp"
#include "robots/simulated_device.hpp"

namespace {

using teleop::JointVector;

constexpr double kPlantPeriodS = 1e-3;  // the plant service at rate_hz 1000
constexpr int kPlantSubsteps = 1;       // plant::PlantSettings::substeps default (no scenario key)
const char* const kRobots[] = {"phantom_premium", "phantom_omni", "spm4b"};

std::map<std::string, double> g_ns;  // benchmark name -> CPU ns per iteration

/// Oscillating torque [N m] that moves each device by about 0.1 rad around home. The 4B-SPM is
/// light: 0.3 N m (the value until issue 13) drove it into its Type-II singularity after ~1 s, so
/// most steps measured were the no-ops of a faulted device; 0.002 N m keeps |theta| < 0.1 rad.
double amplitude(const std::string& robot) { return robot == "spm4b" ? 0.002 : 0.01; }

JointVector torque(int k, double a, const JointVector& hold) {
  JointVector tau(3);
  const double s = std::sin(1e-3 * k);
  tau << a * s, -a * s, 0.5 * a * s;
  return tau + hold;
}

void device_step(benchmark::State& state, std::string robot, bool read_back) {
  const auto model = teleop::robots::make_robot_model(robot);
  auto device = teleop::robots::make_simulated_device(*model, teleop::robots::nominal_friction(robot));
  const JointVector home = JointVector::Zero(3), hold = model->gravity(home);
  const double a = amplitude(robot);
  int k = 0;
  for (auto _ : state) {
    const auto fault = device->step(torque(k++, a, hold), kPlantPeriodS, kPlantSubsteps);
    if (fault != teleop::robots::DeviceFault::none) {
      // A faulted device's step is a no-op: its figure would not be the plant's cost.
      state.SkipWithError(("device faulted (" + std::string(teleop::robots::to_string(fault)) + ") at step " +
                           std::to_string(k) + ": the benchmark torque must keep it clear of faults")
                              .c_str());
      break;
    }
    if (read_back) {
      benchmark::DoNotOptimize(device->q().sum() + device->dq().sum() + device->tip_position().sum() +
                               device->tip_velocity().sum() + device->singularity_measure());
    }
    if (k % 4000 == 0) device->set_state(home, home);  // stay near home
  }
}

enum class ModelCall { inverse_dynamics, forward_dynamics, matrices };

void model_call(benchmark::State& state, std::string robot, ModelCall call) {
  const auto model = teleop::robots::make_robot_model(robot);
  JointVector q(3), dq(3), v(3);
  v << 0.5, -0.3, 0.2;
  int k = 0;
  for (auto _ : state) {
    const double s = 0.2 * std::sin(1e-3 * k++);
    q << s, -s, 0.5 * s;
    dq << 0.2, -0.2, 0.1;
    switch (call) {
      case ModelCall::inverse_dynamics: benchmark::DoNotOptimize(model->inverse_dynamics(q, dq, v)); break;
      case ModelCall::forward_dynamics: benchmark::DoNotOptimize(model->forward_dynamics(q, dq, 1e-2 * v)); break;
      case ModelCall::matrices:
        benchmark::DoNotOptimize(model->mass_matrix(q).sum() + (model->coriolis_matrix(q, dq) * dq).sum() +
                                 model->gravity(q).sum());
        break;
    }
  }
}

class Collect : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      if (r.error_occurred) failed.push_back(r.benchmark_name() + ": " + r.error_message);
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      g_ns[r.benchmark_name()] = r.cpu_accumulated_time * 1e9 / static_cast<double>(r.iterations);
    }
    ConsoleReporter::ReportRuns(runs);
  }
  std::vector<std::string> failed;  ///< benchmarks that stopped with an error
};

double ns(const std::string& name) {
  const auto it = g_ns.find(name);
  return it == g_ns.end() ? NAN : it->second;
}

}  // namespace

int main(int argc, char** argv) {
  auto cli = teleop::bench::parse_cli(argc, argv, "device_benchmark");
  if (!cli) return 2;
  const bool quick = cli->quick;
  int bench_argc = cli->argc();

  for (const std::string robot : kRobots) {
    benchmark::RegisterBenchmark(("device_step/" + robot).c_str(), device_step, robot, false);
    benchmark::RegisterBenchmark(("plant_tick/" + robot).c_str(), device_step, robot, true);
    benchmark::RegisterBenchmark(("model_id/" + robot).c_str(), model_call, robot, ModelCall::inverse_dynamics);
    benchmark::RegisterBenchmark(("model_fd/" + robot).c_str(), model_call, robot, ModelCall::forward_dynamics);
    benchmark::RegisterBenchmark(("model_matrices/" + robot).c_str(), model_call, robot, ModelCall::matrices);
  }
  benchmark::Initialize(&bench_argc, cli->args.data());
  if (benchmark::ReportUnrecognizedArguments(bench_argc, cli->args.data())) return 2;
  Collect reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  constexpr double kTargetFactor = 1000.0;
  nlohmann::json j;
  j["quick"] = quick;
  j["targets"]["realtime_factor_min"] = kTargetFactor;
  std::printf("\nPlant simulation per 1 ms period (CPU time; real-time factor = 1 ms / step, target >= %.0f):\n",
              kTargetFactor);
  std::printf("%-16s %12s %12s %10s %8s   %12s %12s %14s\n", "robot", "step [ns]", "tick [ns]", "rt factor", "target",
              "inv dyn [ns]", "fwd dyn [ns]", "matrices [ns]");
  for (const std::string robot : kRobots) {
    const double step = ns("device_step/" + robot), tick = ns("plant_tick/" + robot);
    const double factor = kPlantPeriodS * 1e9 / step;
    const double id = ns("model_id/" + robot), fd = ns("model_fd/" + robot), mat = ns("model_matrices/" + robot);
    std::printf("%-16s %12.1f %12.1f %10.0f %8s   %12.1f %12.1f %14.1f\n", robot.c_str(), step, tick, factor,
                factor >= kTargetFactor ? "met" : "NOT met", id, fd, mat);
    if (std::isfinite(step)) {
      j["plant"][robot] = {{"step_ns", step}, {"tick_ns", tick}, {"realtime_factor", factor}};
      j["targets"][robot + "_met"] = factor >= kTargetFactor;
    }
    if (std::isfinite(id)) j["model"][robot] = {{"inverse_dynamics_ns", id}, {"forward_dynamics_ns", fd}, {"matrices_ns", mat}};
  }
  for (const auto& f : reporter.failed) std::fprintf(stderr, "device_benchmark: %s\n", f.c_str());
  if (!reporter.failed.empty()) return 1;
  if (!j.contains("plant")) {
    std::fprintf(stderr, "device_benchmark: no device_step benchmark ran (filter?)\n");
    return 1;
  }
  if (!teleop::bench::write_json(cli->json_path, j, "device_benchmark")) return 1;
  return 0;
}
