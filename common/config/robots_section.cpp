// `robots.<name>`: model, initial posture, friction, model error.
#include "config/fields.hpp"
#include "config/sections.hpp"

#include "robots/model_registry.hpp"
#include "robots/robot_model.hpp"

namespace teleop::config {

RobotConfig parse_robot(Fields f, const std::string& name) {
  RobotConfig r;
  r.name = name;
  r.model = f.string("model");
  const auto dof_found = model_dof(r.model);
  if (!dof_found)
    f.fail(f.child_path("model"), "unknown robot model (known: " + list(robots::known_robot_models()) + ")", r.model);
  const int dof = *dof_found;
  r.initial_q = joint_positions(f, "initial_q", r.model, std::vector<double>(dof, 0.0));
  if (f.has("friction")) {
    auto fr = f.map("friction");
    r.friction.viscous_nms_per_rad = per_joint(fr, "viscous", dof, 0.0, false);
    r.friction.coulomb_nm = per_joint(fr, "coulomb", dof, 0.0, false);
    r.friction.smoothing_velocity_rad_s = fr.number("smoothing_velocity", r.friction.smoothing_velocity_rad_s);
    require(r.friction.smoothing_velocity_rad_s > 0, fr, "smoothing_velocity", "must be > 0",
            fmt_num(r.friction.smoothing_velocity_rad_s));
    fr.finish();
    r.friction_given = true;
  }
  r.mass_scale = f.number("mass_scale", r.mass_scale);
  require(r.mass_scale > 0 && r.mass_scale <= 10, f, "mass_scale", "must be in (0, 10]", fmt_num(r.mass_scale));
  if (r.mass_scale != 1.0) {
    // The device that simulates the model says whether it can run a mass-scaled model.
    const auto* model = robots::robot_model_registry().find(r.model);
    const auto* device = model != nullptr ? robots::simulated_device_registry().find(model->device) : nullptr;
    require(device == nullptr || device->refuses_mass_scale.empty(), f, "mass_scale",
            "is not supported for the " + r.model + " (" + (device ? device->refuses_mass_scale : "") + ")",
            fmt_num(r.mass_scale));
  }
  f.finish();
  return r;
}

}  // namespace teleop::config
