// Joint-space station inputs that follow a path of the robot's tip: the tip's position through the
// model's inverse kinematics, its velocity through the model's joint rates (RobotModel::joint_rates:
// the inverted velocity propagation of a virtual chain, seed 003 eqs. 3.13-3.15; J^-1 v for a
// serial arm). Seed 003's trajectories: the lemniscate of the 3RRR (section 4.3.1) and the straight
// line of the Delta-4 (eq. 5.46). The whole path is checked at load, so a path that leaves the
// robot's reach is refused by --check, naming the time and the point, and never reaches a plant.
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "config/fields.hpp"
#include "control/inputs/input_registry.hpp"
#include "robots/robot_model.hpp"

namespace teleop::control::inputs {
namespace {

using config::schema::Node;
using config::schema::Type;

/// `type: lemniscate` (Gerono's, the figure eight of sinusoids): for t >= time_s,
/// p = c + a sin(w t') e1 + b sin(2 w t') e2 with t' = t - time_s, w = 2 pi / period; c before.
/// `type: line`: p = start + v t' for t' in [0, duration_s], held at its ends.
struct TipPathSettings : config::InputSettings {
  bool line = false;
  Vector3 origin_m = Vector3::Zero();  ///< the lemniscate's centre, the line's start [m]
  // lemniscate
  double half_width_m = 0.03;   ///< a [m] along e1
  double half_height_m = 0.015; ///< b [m] along e2
  double period_s = 10.0;       ///< [s]
  std::string plane = "xy";     ///< (e1, e2)
  // line
  Vector3 velocity_m_s = Vector3::Zero();  ///< v [m/s]
  double duration_s = 1.0;                 ///< [s]
  double time_s = 0.0;                     ///< the path starts [s]
};

Vector3 axis(char name) {
  return name == 'x' ? Vector3::UnitX() : name == 'y' ? Vector3::UnitY() : Vector3::UnitZ();
}

/// The tip's path p(t), v(t).
struct TipPath {
  explicit TipPath(const TipPathSettings& s) : s_(s), e1_(axis(s.plane[0])), e2_(axis(s.plane[1])) {}
  /// The span after time_s the path moves in [s] (one period of the lemniscate).
  double span_s() const { return s_.line ? s_.duration_s : s_.period_s; }
  void sample(double t_s, Vector3& p, Vector3& v) const {
    const double t = t_s - s_.time_s;
    if (s_.line) {
      const double tc = std::clamp(t, 0.0, s_.duration_s);
      p = s_.origin_m + s_.velocity_m_s * tc;
      v = (t >= 0 && t < s_.duration_s) ? s_.velocity_m_s : Vector3::Zero();
      return;
    }
    if (t < 0) {
      p = s_.origin_m;
      v.setZero();
      return;
    }
    const double w = 2 * std::numbers::pi / s_.period_s;
    p = s_.origin_m + s_.half_width_m * std::sin(w * t) * e1_ + s_.half_height_m * std::sin(2 * w * t) * e2_;
    v = s_.half_width_m * w * std::cos(w * t) * e1_ + 2 * s_.half_height_m * w * std::cos(2 * w * t) * e2_;
  }

  TipPathSettings s_;
  Vector3 e1_, e2_;
};

class TipPathJointReference final : public JointReferenceGenerator {
 public:
  /// Keeps its own instance of `model`'s kind (the caller's may be gone when the station samples);
  /// the loader checked the path against it (check_reach).
  TipPathJointReference(const TipPathSettings& s, const robots::RobotModel& model)
      : path_(s), model_(robots::make_robot_model(model.name())), last_q_(JointVector::Zero(model.dof())) {}
  JointTarget sample(double t_s) const override {
    Vector3 p, v;
    path_.sample(t_s, p, v);
    const auto q = model_->inverse_kinematics(p);
    const auto dq = q ? model_->joint_rates(*q, v) : std::nullopt;
    // Unreachable only between the load's 1 ms check points: hold the last setpoint's posture at rest.
    if (!q || !dq) return {last_q_, JointVector::Zero(model_->dof())};
    last_q_ = *q;
    return {*q, *dq};
  }
  int dof() const override { return model_->dof(); }

 private:
  TipPath path_;
  std::unique_ptr<robots::RobotModel> model_;
  mutable JointVector last_q_;  ///< the last reachable setpoint's posture
};

/// The load's check: the whole path (one period, or the line's duration), every 1 ms, must have an
/// inverse position and joint rates on the robot's model; the error names `key`.
void check_reach(config::Fields& f, const std::string& key, const TipPathSettings& s, const config::RobotConfig& robot) {
  const auto model = robots::make_robot_model(robot.model);
  const TipPath path(s);
  const double dt = 1e-3;
  const auto steps = static_cast<long>(std::ceil(path.span_s() / dt));
  for (long k = 0; k <= steps; ++k) {
    const double t = s.time_s + std::min(k * dt, path.span_s());
    Vector3 p, v;
    path.sample(t, p, v);
    const auto q = model->inverse_kinematics(p);
    if (!q || !model->joint_rates(*q, v))
      f.fail(f.child_path(key),
             std::string("leaves the reach of the ") + robot.model + (q ? " (singular: no joint rates)" : "") +
                 " at t = " + config::fmt_num(t) + " s",
             "p = [" + config::fmt_num(p.x()) + ", " + config::fmt_num(p.y()) + ", " + config::fmt_num(p.z()) + "] m");
  }
}

std::vector<double> values(const Vector3& v) { return {v.x(), v.y(), v.z()}; }

JointInputEntry lemniscate_entry() {
  return {.name = "lemniscate",
          .schema = [] {
            const TipPathSettings d;
            return std::vector<Node>{
                {.key = "center_m", .type = Type::numbers, .fallback = values(d.origin_m), .unit = "m",
                 .range = "[-10, 10]", .meaning = "lemniscate: its centre (the crossing) in the robot's base frame",
                 .size = 3},
                {.key = "half_width_m", .type = Type::number, .fallback = d.half_width_m, .unit = "m",
                 .range = "(0, 10]", .meaning = "lemniscate: a, the half width along the plane's first axis"},
                {.key = "half_height_m", .type = Type::number, .fallback = d.half_height_m, .unit = "m",
                 .range = "[0, 10]", .meaning = "lemniscate: b, the lobes' half height along the second axis"},
                {.key = "period_s", .type = Type::number, .fallback = d.period_s, .unit = "s", .range = "(0, 86400]",
                 .meaning = "lemniscate: one figure eight"},
                {.key = "plane", .type = Type::enumeration, .fallback = d.plane,
                 .meaning = "lemniscate: its (e1, e2) axes", .names = {"xy", "xz", "yz"}},
                {.key = "time_s", .type = Type::number, .fallback = d.time_s, .unit = "s", .range = "[0, 86400]",
                 .meaning = "lemniscate: the path starts (the centre, at rest, before)"}};
          },
          .parse = [](config::Fields& f, const InputSectionContext& ctx) {
            auto s = std::make_shared<TipPathSettings>();
            s->origin_m = f.vector3("center_m", s->origin_m);
            s->half_width_m = f.number("half_width_m", s->half_width_m);
            s->half_height_m = f.number("half_height_m", s->half_height_m);
            s->period_s = f.number("period_s", s->period_s);
            s->plane = f.string("plane", s->plane);
            config::require(s->plane == "xz" || s->plane == "xy" || s->plane == "yz", f, "plane",
                            "must be xy, xz or yz", s->plane);
            s->time_s = f.number("time_s", s->time_s);
            check_reach(f, "half_width_m", *s, ctx.robot);
            return std::shared_ptr<const config::InputSettings>(s);
          },
          .build = [](const config::InputSettings& settings,
                      const robots::RobotModel& model) -> std::unique_ptr<JointReferenceGenerator> {
            return std::make_unique<TipPathJointReference>(dynamic_cast<const TipPathSettings&>(settings), model);
          }};
}

JointInputEntry line_entry() {
  return {.name = "line",
          .schema = [] {
            const TipPathSettings d;
            return std::vector<Node>{
                {.key = "start_m", .type = Type::numbers, .required = true, .unit = "m", .range = "[-10, 10]",
                 .meaning = "line: the tip's start in the robot's base frame", .size = 3},
                {.key = "velocity_m_s", .type = Type::numbers, .required = true, .unit = "m/s", .range = "[-10, 10]",
                 .meaning = "line: the tip's constant velocity", .size = 3},
                {.key = "duration_s", .type = Type::number, .required = true, .unit = "s", .range = "(0, 86400]",
                 .meaning = "line: how long the tip moves; it holds at the end afterwards"},
                {.key = "time_s", .type = Type::number, .fallback = d.time_s, .unit = "s", .range = "[0, 86400]",
                 .meaning = "line: the motion starts (at rest at start_m before)"}};
          },
          .parse = [](config::Fields& f, const InputSectionContext& ctx) {
            auto s = std::make_shared<TipPathSettings>();
            s->line = true;
            for (const char* key : {"start_m", "velocity_m_s"})
              if (!f.has(key)) f.fail(f.child_path(key), "is required", "");
            s->origin_m = f.vector3("start_m", s->origin_m);
            s->velocity_m_s = f.vector3("velocity_m_s", s->velocity_m_s);
            s->duration_s = f.number("duration_s");
            s->time_s = f.number("time_s", s->time_s);
            check_reach(f, "duration_s", *s, ctx.robot);
            return std::shared_ptr<const config::InputSettings>(s);
          },
          .build = [](const config::InputSettings& settings,
                      const robots::RobotModel& model) -> std::unique_ptr<JointReferenceGenerator> {
            return std::make_unique<TipPathJointReference>(dynamic_cast<const TipPathSettings&>(settings), model);
          }};
}

}  // namespace

void register_tip_path_inputs(core::Registry<JointInputEntry>& registry) {
  registry.add(lemniscate_entry());
  registry.add(line_entry());
}

}  // namespace teleop::control::inputs
