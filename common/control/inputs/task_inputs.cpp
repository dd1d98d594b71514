// The built-in task-space station inputs: circle (seed 002 eq. 4.1), step and CSV replay.
#include <memory>
#include <string>
#include <vector>

#include "config/fields.hpp"
#include "control/inputs/builtin_inputs.hpp"
#include "control/inputs/input_registry.hpp"

namespace teleop::control::inputs {
namespace {

using config::schema::Node;
using config::schema::Type;

std::vector<double> vector3_values(const Vector3& v) { return {v.x(), v.y(), v.z()}; }

TaskInputEntry task_circle_entry() {
  return {.name = "circle",
          .schema = [] {
            const CircleSettings d;
            return std::vector<Node>{
                {.key = "center_m", .type = Type::numbers, .fallback = vector3_values(d.center_m), .unit = "m",
                 .range = "[-10, 10]", .meaning = "circle centre in the robot's base frame", .size = 3},
                {.key = "radius_m", .type = Type::number, .required = true, .unit = "m", .range = "(0, 10]",
                 .meaning = "circle radius"},
                {.key = "period_s", .type = Type::number, .required = true, .unit = "s", .range = "(0, 86400]",
                 .meaning = "circle period"},
                {.key = "plane", .type = Type::enumeration, .fallback = d.plane, .meaning = "the circle's (e1, e2) axes",
                 .names = {"xz", "xy", "yz"}}};
          },
          .parse = [](config::Fields& f, const InputSectionContext&) {
            auto s = std::make_shared<CircleSettings>();
            s->center_m = f.vector3("center_m", s->center_m);
            s->radius_m = f.number("radius_m");  // the schema's ranges are enforced by the reader
            s->period_s = f.number("period_s");
            s->plane = f.string("plane", s->plane);
            config::require(s->plane == "xz" || s->plane == "xy" || s->plane == "yz", f, "plane",
                            "must be xz, xy or yz", s->plane);
            return std::shared_ptr<const config::InputSettings>(s);
          },
          .build = [](const config::InputSettings& settings) -> std::unique_ptr<ReferenceGenerator> {
            const auto& s = dynamic_cast<const CircleSettings&>(settings);
            return std::make_unique<CircleReference>(s.center_m, s.radius_m, s.period_s, s.plane);
          }};
}

TaskInputEntry task_step_entry() {
  return {.name = "step",
          .schema = [] {
            const TaskStepSettings d;
            return std::vector<Node>{
                {.key = "start_m", .type = Type::numbers, .fallback = vector3_values(d.start_m), .unit = "m",
                 .range = "[-10, 10]", .meaning = "step: the tip position before time_s", .size = 3},
                {.key = "target_m", .type = Type::numbers, .fallback = vector3_values(d.target_m), .unit = "m",
                 .range = "[-10, 10]", .meaning = "step: the tip position from time_s on", .size = 3},
                {.key = "time_s", .type = Type::number, .fallback = d.time_s, .unit = "s", .range = "[0, 86400]",
                 .meaning = "step time"}};
          },
          .parse = [](config::Fields& f, const InputSectionContext&) {
            auto s = std::make_shared<TaskStepSettings>();
            s->start_m = f.vector3("start_m", s->start_m);
            s->target_m = f.vector3("target_m", s->target_m);
            s->time_s = f.number("time_s", s->time_s);
            return std::shared_ptr<const config::InputSettings>(s);
          },
          .build = [](const config::InputSettings& settings) -> std::unique_ptr<ReferenceGenerator> {
            const auto& s = dynamic_cast<const TaskStepSettings&>(settings);
            return std::make_unique<StepReference>(s.start_m, s.target_m, s.time_s);
          }};
}

TaskInputEntry task_csv_entry() {
  return {.name = "csv",
          .schema = [] {
            return std::vector<Node>{{.key = "file", .type = Type::string, .required = true,
                                      .meaning = "CSV t_s,x,y,z with a header row, relative to the scenario's folder"}};
          },
          .parse = [](config::Fields& f, const InputSectionContext& ctx) {
            auto s = std::make_shared<CsvSettings>();
            s->file = input_file(f, "file", ctx);
            return std::shared_ptr<const config::InputSettings>(s);
          },
          .build = [](const config::InputSettings& settings) -> std::unique_ptr<ReferenceGenerator> {
            return std::make_unique<CsvReference>(dynamic_cast<const CsvSettings&>(settings).file);
          }};
}

}  // namespace

void register_task_inputs(core::Registry<TaskInputEntry>& registry) {
  registry.add(task_circle_entry());
  registry.add(task_step_entry());
  registry.add(task_csv_entry());
}

}  // namespace teleop::control::inputs
