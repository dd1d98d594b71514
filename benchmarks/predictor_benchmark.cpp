// Cost of one predictor tick (predict + commit) for h = 5 ms and h = 500 ms at Ts = 1 ms in every
// mode, the ratio cost(500 ms) / cost(5 ms), and the accuracy that forward_amortized trades for its
// flat cost: how far its prediction is from the exact forward integration's, per background budget.
//
//   build/bin/predictor_benchmark [--quick] [--json FILE] [Google Benchmark flags]
//
// --quick: short runs (min_time 0.02 s, a 2 s accuracy loop), for the smoke test; figures are noisy.
// Google Benchmark's own flags (--benchmark_filter, --benchmark_min_time, ...) still work.
//
// Accuracy study (stdout table "forward_amortized accuracy"): PHANToM Omni behind an n-tick input
// delay (h = 500 ms), PD+G tracking (Kp 2.5, Kd 0.05) on a joint sinusoid of period 6 s, driven by
// the exact forward_integration prediction. The plant differs from the controller's model as a real
// one would: masses 2 % heavier (robots::ScaledMassModel; docs/predictor.md: at +10 % the 500 ms loop
// is no longer stable) and 1.5 times the nominal friction, which the model has at its nominal value. Every forward_amortized variant sees the same measurements and
// inputs; per variant: max over t >= 1 s of |rho_amortized - rho_forward| (q [rad], dq [rad/s]) and
// of the prediction error |rho(t) - x(t + h)| against the plant, and the largest age of the
// measurement behind the prediction [ticks].
//
// JSON written by --json FILE (times: wall-clock ns per tick, Google Benchmark's "Time" column, as in
// the table; errors in rad and rad/s):
//   {"predictor": {"<mode>": {"h5_ns": .., "h500_ns": .., "ratio": ..}, ...},
//    "amortized_accuracy": {"horizon_s": 0.5, "reference_error_q_rad": .., "reference_error_dq_rad_s": ..,
//        "steps": {"<steps per tick>": {"vs_forward_q_rad": .., "vs_forward_dq_rad_s": ..,
//                  "error_q_rad": .., "error_dq_rad_s": .., "max_anchor_age_ticks": ..}, ...}},
//    "targets": {"forward_amortized_h5_ns_max": 5000, "forward_amortized_ratio_max": 1.2,
//                "forward_amortized_h5_met": bool, "forward_amortized_h500_met": bool,
//                "forward_amortized_ratio_met": bool},
//    "quick": bool}
// <mode> is incremental_rectangle, incremental_trapezoid, forward_integration, forward_amortized
// (the default amortized_steps_per_tick). reference_error_* is forward_integration's own
// prediction error against the plant (the model error's share).
// Exit status: 0 on success, 1 if a benchmark did not run or the JSON file cannot be written.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "control/pd_gravity.hpp"
#include "control/predictor.hpp"
#include "robots/friction.hpp"
#include "bench_cli.hpp"
#include "robots/robot_model.hpp"
#include "robots/scaled_mass_model.hpp"
#include "robots/simulated_robot.hpp"

namespace {

using teleop::JointVector;
using teleop::control::JointState;
using teleop::control::KrsticPredictor;
using teleop::control::PredictorConfig;
using teleop::control::PredictorMode;
using teleop::control::PredictorAdaptation;

constexpr double kTs = 1e-3;
constexpr double kPi = 3.14159265358979323846;

void BM_PredictorTick(benchmark::State& st, PredictorMode mode, double h, PredictorAdaptation adaptation) {
  const auto model = teleop::robots::make_robot_model("phantom_omni");
  PredictorConfig c;
  c.sample_time_s = kTs;
  c.horizon_s = h;
  c.max_horizon_s = 1.0;
  c.mode = mode;
  c.adaptation = adaptation;
  KrsticPredictor p(*model, c);
  JointVector q0(3);
  q0 << 0.0, 0.1, 0.0;
  p.reset(model->gravity(q0));
  JointState x{q0, JointVector::Zero(3)};
  int64_t k = 0;
  for (auto _ : st) {
    // A slowly moving measured state and input, so nothing is constant-folded.
    const double t = kTs * static_cast<double>(k++);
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

struct Accuracy {
  double vs_forward_q = 0, vs_forward_dq = 0;  // max |rho - rho_forward|
  double error_q = 0, error_dq = 0;            // max |rho(t) - x(t + h)|
  int64_t max_anchor_age = 0;                  // ticks
};

double max_abs(const JointVector& v) { return v.cwiseAbs().maxCoeff(); }

/// The closed loop of the accuracy study (file comment); returns the reference's own error in
/// `reference` and one Accuracy per entry of `steps`.
std::vector<Accuracy> amortized_accuracy(const std::vector<int>& steps, double h, double t_end, Accuracy& reference) {
  using namespace teleop;
  const auto model = robots::make_robot_model("phantom_omni");
  const auto plant_model = robots::with_mass_scale(robots::make_robot_model("phantom_omni"), 1.02);
  const robots::JointFriction model_friction = robots::nominal_friction("phantom_omni");
  robots::JointFriction plant_friction = model_friction;
  plant_friction.viscous *= 1.5;
  plant_friction.coulomb *= 1.5;
  const int n = static_cast<int>(std::lround(h / kTs));
  JointVector q0(3);
  q0 << 0.0, 0.1, 0.0;
  const JointVector u_hold = model->gravity(q0);

  PredictorConfig c;
  c.sample_time_s = kTs;
  c.horizon_s = h;
  c.max_horizon_s = 1.0;
  c.friction = model_friction;
  c.mode = PredictorMode::forward_integration;
  KrsticPredictor forward(*model, c);
  std::vector<std::unique_ptr<KrsticPredictor>> amortized;
  for (const int s : steps) {
    c.mode = PredictorMode::forward_amortized;
    c.amortized_steps_per_tick = s;
    amortized.push_back(std::make_unique<KrsticPredictor>(*model, c));
  }
  forward.reset(u_hold);
  for (auto& p : amortized) p->reset(u_hold);

  robots::SimulatedRobot plant(*plant_model, plant_friction);
  plant.set_state(q0, JointVector::Zero(3));
  plant.set_end_stops(true);
  std::deque<JointVector> fifo(static_cast<size_t>(n), u_hold);
  const control::PdGains gains{JointVector::Constant(3, 2.5), JointVector::Constant(3, 0.05)};

  // Predictions made at tick k, compared with the plant at tick k + n.
  std::deque<std::vector<JointState>> pending;
  std::vector<Accuracy> out(steps.size());
  const auto ticks = static_cast<int64_t>(std::lround(t_end / kTs));
  const auto settle = static_cast<int64_t>(std::lround(1.0 / kTs));
  const double w = 2 * kPi / 6.0;
  for (int64_t k = 0; k < ticks; ++k) {
    const double t = k * kTs;
    const JointState x = plant.state();
    if (static_cast<int64_t>(pending.size()) == n) {  // the front was made at tick k - n for now
      const std::vector<JointState>& made = pending.front();
      if (k - n >= settle) {
        reference.error_q = std::max(reference.error_q, max_abs(made[0].q - x.q));
        reference.error_dq = std::max(reference.error_dq, max_abs(made[0].dq - x.dq));
        for (size_t i = 0; i < steps.size(); ++i) {
          out[i].error_q = std::max(out[i].error_q, max_abs(made[i + 1].q - x.q));
          out[i].error_dq = std::max(out[i].error_dq, max_abs(made[i + 1].dq - x.dq));
        }
      }
      pending.pop_front();
    }
    const JointState rho = forward.predict(x);
    std::vector<JointState> made{rho};
    for (size_t i = 0; i < amortized.size(); ++i) {
      const JointState r = amortized[i]->predict(x);
      made.push_back(r);
      if (k >= settle) {
        out[i].vs_forward_q = std::max(out[i].vs_forward_q, max_abs(r.q - rho.q));
        out[i].vs_forward_dq = std::max(out[i].vs_forward_dq, max_abs(r.dq - rho.dq));
      }
    }
    pending.push_back(std::move(made));
    // Reference seen at the plant h later: qd(t + h) is what the prediction is compared against.
    JointVector qd = q0, dqd(3);
    const double tr = t + h;
    qd(0) += 0.3 * std::sin(w * tr);
    qd(1) += 0.15 * std::sin(w * tr + 0.5);
    qd(2) += 0.2 * std::sin(w * tr + 1.0);
    dqd << 0.3 * w * std::cos(w * tr), 0.15 * w * std::cos(w * tr + 0.5), 0.2 * w * std::cos(w * tr + 1.0);
    const JointVector u = model->saturate(
        control::pd_gravity(control::PdForm::tracking, gains, rho.q, rho.dq, qd, dqd, model->gravity(rho.q)));
    forward.commit_input(u);
    for (auto& p : amortized) p->commit_input(u);
    fifo.push_back(u);
    const JointVector applied = fifo.front();
    fifo.pop_front();
    plant.step(applied, kTs);
  }
  for (size_t i = 0; i < steps.size(); ++i) {
    // The anchor measurement is ~n / (s - 1) ticks old when it lands and ages one tick per tick
    // until the next one lands: the worst age is about twice the catch-up time.
    const int s = steps[i];
    out[i].max_anchor_age = 2 * static_cast<int64_t>(std::ceil(static_cast<double>(n) / (s - 1)));
  }
  return out;
}

struct Variant {
  const char* name;
  PredictorMode mode;
  PredictorAdaptation adaptation = PredictorAdaptation::none;
};
// The modes, then forward_amortized with each adaptation (docs/predictor.md, "Robustness to model error").
const Variant kModes[] = {
    {"incremental_rectangle", PredictorMode::incremental_rectangle},
    {"incremental_trapezoid", PredictorMode::incremental_trapezoid},
    {"forward_integration", PredictorMode::forward_integration},
    {"forward_amortized", PredictorMode::forward_amortized},
    {"forward_amortized+identification", PredictorMode::forward_amortized, PredictorAdaptation::identification},
    {"forward_amortized+disturbance_observer", PredictorMode::forward_amortized,
     PredictorAdaptation::disturbance_observer}};

}  // namespace

int main(int argc, char** argv) {
  // Own flags first; the rest goes to Google Benchmark.
  auto cli = teleop::bench::parse_cli(argc, argv, "predictor_benchmark");
  if (!cli) return 2;
  const bool quick = cli->quick;
  int bench_argc = cli->argc();

  for (const auto& [name, mode, adaptation] : kModes) {
    for (const double h : {0.005, 0.5}) {
      const std::string bm = std::string("predictor_tick/") + name + "/h_ms:" + std::to_string(int(h * 1e3));
      benchmark::RegisterBenchmark(bm.c_str(), BM_PredictorTick, mode, h, adaptation)->Unit(benchmark::kNanosecond);
    }
  }
  benchmark::Initialize(&bench_argc, cli->args.data());
  if (benchmark::ReportUnrecognizedArguments(bench_argc, cli->args.data())) return 2;
  RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);

  nlohmann::json j;
  j["quick"] = quick;
  std::printf("\nPredictor cost per tick (predict + commit, PHANToM Omni model, Ts = 1 ms):\n");
  std::printf("%-40s %14s %14s %10s\n", "mode", "h = 5 ms [ns]", "h = 500 ms [ns]", "ratio");
  for (const auto& [name, mode, adaptation] : kModes) {
    const std::string base = std::string("predictor_tick/") + name + "/h_ms:";
    const auto a = reporter.ns_per_tick.find(base + "5"), b = reporter.ns_per_tick.find(base + "500");
    if (a == reporter.ns_per_tick.end() || b == reporter.ns_per_tick.end()) continue;
    std::printf("%-40s %14.1f %14.1f %10.2f\n", name, a->second, b->second, b->second / a->second);
    j["predictor"][name] = {{"h5_ns", a->second}, {"h500_ns", b->second}, {"ratio", b->second / a->second}};
  }

  constexpr double kTargetNs = 5000.0, kTargetRatio = 1.2;
  if (j.contains("predictor") && j["predictor"].contains("forward_amortized")) {
    const auto& fa = j["predictor"]["forward_amortized"];
    const double h5 = fa["h5_ns"], h500 = fa["h500_ns"], ratio = fa["ratio"];
    j["targets"] = {{"forward_amortized_h5_ns_max", kTargetNs},     {"forward_amortized_ratio_max", kTargetRatio},
                    {"forward_amortized_h5_met", h5 <= kTargetNs},   {"forward_amortized_h500_met", h500 <= kTargetNs},
                    {"forward_amortized_ratio_met", ratio <= kTargetRatio}};
    std::printf("targets: forward_amortized <= %.0f ns per tick (h = 5 ms: %s, h = 500 ms: %s), ratio <= %.1f (%s)\n",
                kTargetNs, h5 <= kTargetNs ? "met" : "NOT met", h500 <= kTargetNs ? "met" : "NOT met", kTargetRatio,
                ratio <= kTargetRatio ? "met" : "NOT met");
  }

  const std::vector<int> steps{2, 4, 6, 10, 20, 50};
  const double h = 0.5;
  Accuracy reference;
  const auto acc = amortized_accuracy(steps, h, quick ? 2.0 : 10.0, reference);
  std::printf("\nforward_amortized accuracy at h = 500 ms (plant: masses +2 %%, friction x1.5; max over t >= 1 s):\n");
  std::printf("forward_integration's own prediction error vs plant: q %.3e rad, dq %.3e rad/s\n", reference.error_q,
              reference.error_dq);
  std::printf("%6s %14s %16s %14s %16s %12s\n", "steps", "vs fwd q [rad]", "vs fwd dq [rad/s]", "err q [rad]",
              "err dq [rad/s]", "age [ticks]");
  j["amortized_accuracy"]["horizon_s"] = h;
  j["amortized_accuracy"]["reference_error_q_rad"] = reference.error_q;
  j["amortized_accuracy"]["reference_error_dq_rad_s"] = reference.error_dq;
  for (size_t i = 0; i < steps.size(); ++i) {
    const Accuracy& a = acc[i];
    std::printf("%6d %14.3e %16.3e %14.3e %16.3e %12lld\n", steps[i], a.vs_forward_q, a.vs_forward_dq, a.error_q,
                a.error_dq, static_cast<long long>(a.max_anchor_age));
    j["amortized_accuracy"]["steps"][std::to_string(steps[i])] = {
        {"vs_forward_q_rad", a.vs_forward_q}, {"vs_forward_dq_rad_s", a.vs_forward_dq}, {"error_q_rad", a.error_q},
        {"error_dq_rad_s", a.error_dq},       {"max_anchor_age_ticks", a.max_anchor_age}};
  }
  benchmark::Shutdown();

  if (!j.contains("predictor")) {
    std::fprintf(stderr, "predictor_benchmark: no benchmark ran (filter?)\n");
    return 1;
  }
  if (!teleop::bench::write_json(cli->json_path, j, "predictor_benchmark")) return 1;
  return 0;
}
