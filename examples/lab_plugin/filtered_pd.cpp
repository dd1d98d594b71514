#include "filtered_pd.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "config/fields.hpp"
#include "control/laws/builtin_laws.hpp"  // control::laws::joint_vector

namespace lab {

using teleop::JointVector;
namespace config = teleop::config;
namespace control = teleop::control;

namespace {

constexpr std::string_view kName = "filtered_pd";

/// The filter's output, added to the controller's CSV after its own columns.
constexpr teleop::runfolder::ColumnSpec kColumns[] = {
    {"dq_filtered", teleop::runfolder::Repeat::per_joint, teleop::runfolder::ColumnType::real, "rad/s",
     "low-pass filtered measured velocity the law damps with (filtered_pd, examples/lab_plugin)"},
};

/// fc [Hz] below which a sampled first-order filter is meaningful at period Ts [s]: the Nyquist frequency.
double nyquist_hz(double sample_time_s) { return 0.5 / sample_time_s; }

std::string numbers_text(const JointVector& v) {
  std::ostringstream out;
  out << '[';
  for (Eigen::Index i = 0; i < v.size(); ++i) out << (i ? ", " : "") << v(i);
  return out.str() + ']';
}

std::vector<config::schema::Node> schema() {
  using config::schema::Type;
  return {{.key = "kp", .type = Type::per_joint, .required = true, .unit = "N m/rad", .range = "[0, 10000]",
           .meaning = "proportional gain per joint"},
          {.key = "kd", .type = Type::per_joint, .required = true, .unit = "N m s/rad", .range = "[0, 1000]",
           .meaning = "damping gain per joint, on the filtered velocity error"},
          // A range in words: the loader does not know the service's rate when it reads this section,
          // so the upper bound is checked when the law is built (build()).
          {.key = "velocity_cutoff_hz", .type = Type::number, .required = true, .unit = "Hz",
           .range = "(0, rate_hz / 2)", .meaning = "cut-off of the first-order low-pass on the measured velocity"}};
}

std::shared_ptr<const config::LawSettings> parse(config::Fields& f, const control::LawSectionContext& ctx) {
  auto s = std::make_shared<FilteredPdSettings>();
  // per_joint: one finite number per joint, each >= 0; the schema's range is enforced by the reader.
  s->kp_nm_per_rad = config::per_joint(f, "kp", ctx.dof, 0.0, false);
  s->kd_nms_per_rad = config::per_joint(f, "kd", ctx.dof, 0.0, false);
  s->velocity_cutoff_hz = f.number("velocity_cutoff_hz");
  config::require(s->velocity_cutoff_hz > 0.0, f, "velocity_cutoff_hz", "must be > 0 Hz",
                  config::fmt_num(s->velocity_cutoff_hz));
  // The service's period is known at load: `teleop_launch --check` reports a cut-off the filter cannot have.
  config::require(s->velocity_cutoff_hz < nyquist_hz(ctx.sample_time_s), f, "velocity_cutoff_hz",
                  "must be below the Nyquist frequency 0.5 / Ts = " + config::fmt_num(nyquist_hz(ctx.sample_time_s)) +
                      " Hz of the service's period Ts = " + config::fmt_num(ctx.sample_time_s) + " s",
                  config::fmt_num(s->velocity_cutoff_hz));
  return s;
}

std::unique_ptr<control::ControlLaw> build(const control::LawBuildContext& ctx) {
  const auto& s = control::settings_of<FilteredPdSettings>(ctx);
  // Checked at load too (parse); here against the period the law is built for.
  const double nyquist = nyquist_hz(ctx.sample_time_s);
  if (!(s.velocity_cutoff_hz < nyquist))
    throw config::ScenarioError(ctx.where + ".velocity_cutoff_hz: must be below the Nyquist frequency 0.5 / Ts = " +
                                config::fmt_num(nyquist) + " Hz of the service's period Ts = " +
                                config::fmt_num(ctx.sample_time_s) + " s (got '" +
                                config::fmt_num(s.velocity_cutoff_hz) + "')");
  return std::make_unique<FilteredPdLaw>(ctx.model, control::laws::joint_vector(s.kp_nm_per_rad),
                                         control::laws::joint_vector(s.kd_nms_per_rad), s.velocity_cutoff_hz,
                                         ctx.sample_time_s);
}

}  // namespace

FirstOrderLowPass::FirstOrderLowPass(double cutoff_hz, double sample_time_s, int size)
    : pole_(std::exp(-2.0 * std::numbers::pi * cutoff_hz * sample_time_s)), y_(JointVector::Zero(size)) {
  if (!(std::isfinite(cutoff_hz) && cutoff_hz > 0.0) || !(std::isfinite(sample_time_s) && sample_time_s > 0.0))
    throw std::invalid_argument("FirstOrderLowPass: need a cut-off > 0 Hz and a sample time > 0 s");
  if (!(cutoff_hz < nyquist_hz(sample_time_s)))
    throw std::invalid_argument("FirstOrderLowPass: the cut-off " + std::to_string(cutoff_hz) +
                                " Hz is not below the Nyquist frequency " + std::to_string(nyquist_hz(sample_time_s)) +
                                " Hz");
  if (size < 1 || size > teleop::kMaxJoints)
    throw std::invalid_argument("FirstOrderLowPass: size must be 1.." + std::to_string(teleop::kMaxJoints));
}

const JointVector& FirstOrderLowPass::update(const JointVector& x) {
  if (x.size() != y_.size()) throw std::invalid_argument("FirstOrderLowPass::update: wrong input size");
  if (!started_) {
    y_ = x;
    started_ = true;
  } else {
    y_ = pole_ * y_ + (1.0 - pole_) * x;
  }
  return y_;
}

FilteredPdLaw::FilteredPdLaw(const teleop::robots::RobotModel& model, const JointVector& kp, const JointVector& kd,
                             double velocity_cutoff_hz, double sample_time_s)
    : model_(model), kp_(kp), kd_(kd), cutoff_hz_(velocity_cutoff_hz), sample_time_s_(sample_time_s),
      filter_(velocity_cutoff_hz, sample_time_s, model.dof()) {
  if (kp_.size() != model.dof() || kd_.size() != model.dof())
    throw std::invalid_argument("filtered_pd: kp and kd need one entry per joint");
}

std::string FilteredPdLaw::name() const { return std::string(kName); }

JointVector FilteredPdLaw::compute(const JointVector& q, const JointVector& dq, const JointVector& qd,
                                   const JointVector& dqd, bool& clipped) {
  const JointVector& dq_filtered = filter_.update(dq);
  JointVector tau = model_.gravity(q);
  tau += kp_.cwiseProduct(qd - q) + kd_.cwiseProduct(dqd - dq_filtered);
  clipped = (tau.cwiseAbs().array() > model_.limits().tau_max.array()).any();
  return tau;
}

std::vector<std::string> FilteredPdLaw::csv_columns() const {
  std::vector<std::string> names;
  for (const auto& column : teleop::runfolder::expand(kColumns, model_.dof())) names.push_back(column.name);
  return names;
}

void FilteredPdLaw::report(nlohmann::json& design) const {
  design["kp"] = std::vector<double>(kp_.data(), kp_.data() + kp_.size());
  design["kd"] = std::vector<double>(kd_.data(), kd_.data() + kd_.size());
  design["velocity_cutoff_hz"] = cutoff_hz_;
  design["filter_pole"] = filter_.pole();
  design["sample_time_s"] = sample_time_s_;
}

std::vector<std::string> FilteredPdLaw::startup_log() const {
  return {"kp = " + numbers_text(kp_) + " N m/rad, kd = " + numbers_text(kd_) + " N m s/rad",
          "velocity low-pass: fc = " + config::fmt_num(cutoff_hz_) + " Hz, pole " + config::fmt_num(filter_.pole()) +
              " at Ts = " + config::fmt_num(sample_time_s_) + " s"};
}

control::LawEntry filtered_pd_entry() {
  return {.name = kName,
          .runs_in_station = false,
          .supports_predictor = false,  // the Krstic predictor is built around the PD+G laws
          .schema = schema,
          .parse = parse,
          .build = build,
          .columns = kColumns};
}

}  // namespace lab
