// The built-in joint-space station inputs: step, ramp and CSV replay of a joint setpoint.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/fields.hpp"
#include "control/inputs/builtin_inputs.hpp"
#include "control/inputs/input_registry.hpp"

namespace teleop::control::inputs {
namespace {

using config::schema::Node;
using config::schema::Type;

/// The keys step and ramp share; `ramp` adds duration_s.
std::vector<Node> step_keys(bool ramp) {
  const JointStepSettings d;
  std::vector<Node> keys{
      {.key = "start", .type = Type::per_joint, .default_note = "the robot's initial_q", .unit = "rad",
       .range = "inside the joint limits", .meaning = "step and ramp: the setpoint before time_s"},
      {.key = "target", .type = Type::per_joint, .required = true, .unit = "rad", .range = "inside the joint limits",
       .meaning = "step and ramp: the setpoint reached"},
      {.key = "time_s", .type = Type::number, .fallback = d.time_s, .unit = "s", .range = "[0, 86400]",
       .meaning = "the step time / the ramp's start"}};
  if (ramp)
    keys.push_back({.key = "duration_s", .type = Type::number, .required = true, .unit = "s", .range = "(0, 86400]",
                    .meaning = "the ramp's length"});
  return keys;
}

std::shared_ptr<const config::InputSettings> parse_step(config::Fields& f, const InputSectionContext& ctx, bool ramp) {
  auto s = std::make_shared<JointStepSettings>();
  s->start_rad = config::joint_positions(f, "start", ctx.robot.model, ctx.robot.initial_q);
  s->target_rad = config::joint_positions(f, "target", ctx.robot.model);
  s->time_s = f.number("time_s", s->time_s);
  if (ramp) s->duration_s = f.number("duration_s");
  return s;
}

/// start and target as the model's joint vectors (the loader checked them against its limits).
std::pair<JointVector, JointVector> ends(const JointStepSettings& s, const robots::RobotModel& model) {
  if (static_cast<int>(s.start_rad.size()) != model.dof() || static_cast<int>(s.target_rad.size()) != model.dof())
    throw std::invalid_argument("joint step: start has " + std::to_string(s.start_rad.size()) + " entries, target " +
                                std::to_string(s.target_rad.size()) + ", the model " + std::to_string(model.dof()) +
                                " joints");
  const auto as_vector = [](const std::vector<double>& v) -> JointVector {
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  };
  return {as_vector(s.start_rad), as_vector(s.target_rad)};
}

JointInputEntry joint_step_entry() {
  return {.name = "step",
          .schema = [] { return step_keys(false); },
          .parse = [](config::Fields& f, const InputSectionContext& ctx) { return parse_step(f, ctx, false); },
          .build = [](const config::InputSettings& settings,
                      const robots::RobotModel& model) -> std::unique_ptr<JointReferenceGenerator> {
            const auto& s = dynamic_cast<const JointStepSettings&>(settings);
            const auto [start, target] = ends(s, model);
            return std::make_unique<StepJointReference>(start, target, s.time_s);
          }};
}

JointInputEntry joint_ramp_entry() {
  return {.name = "ramp",
          .schema = [] { return step_keys(true); },
          .parse = [](config::Fields& f, const InputSectionContext& ctx) { return parse_step(f, ctx, true); },
          .build = [](const config::InputSettings& settings,
                      const robots::RobotModel& model) -> std::unique_ptr<JointReferenceGenerator> {
            const auto& s = dynamic_cast<const JointStepSettings&>(settings);
            const auto [start, target] = ends(s, model);
            return std::make_unique<RampJointReference>(start, target, s.time_s, s.duration_s);
          }};
}

JointInputEntry joint_csv_entry() {
  return {.name = "csv",
          .schema = [] {
            return std::vector<Node>{
                {.key = "file", .type = Type::string, .required = true,
                 .meaning = "CSV t_s,q0,...,q{n-1} with a header row, relative to the scenario's folder"}};
          },
          .parse = [](config::Fields& f, const InputSectionContext& ctx) {
            auto s = std::make_shared<CsvSettings>();
            s->file = input_file(f, "file", ctx);
            return std::shared_ptr<const config::InputSettings>(s);
          },
          .build = [](const config::InputSettings& settings,
                      const robots::RobotModel& model) -> std::unique_ptr<JointReferenceGenerator> {
            return std::make_unique<CsvJointReference>(dynamic_cast<const CsvSettings&>(settings).file, model.limits());
          }};
}

}  // namespace

void register_joint_inputs(core::Registry<JointInputEntry>& registry) {
  registry.add(joint_step_entry());
  registry.add(joint_ramp_entry());
  registry.add(joint_csv_entry());
}

}  // namespace teleop::control::inputs
