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
  if (f.has("initial_tip_m")) {
    reject_keys(f, {"initial_q"}, "not allowed with initial_tip_m (the posture follows from it)");
    const Vector3 tip = f.vector3("initial_tip_m", Vector3::Zero());
    const auto q = robots::make_robot_model(r.model)->inverse_kinematics(tip);
    if (!q)
      f.fail(f.child_path("initial_tip_m"), "out of the " + r.model + "'s reach (no inverse kinematics there)",
             fmt_num(tip.x()) + ", " + fmt_num(tip.y()) + ", " + fmt_num(tip.z()));
    r.initial_q.assign(q->data(), q->data() + q->size());
  }
  r.initial_q = joint_positions(f, "initial_q", r.model, r.initial_q.empty() ? std::vector<double>(dof, 0.0) : r.initial_q);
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
    const auto* device = robots::device_entry_of(r.model);
    require(device == nullptr || device->refuses_mass_scale.empty(), f, "mass_scale",
            "is not supported for the " + r.model + " (" + (device ? device->refuses_mass_scale : "") + ")",
            fmt_num(r.mass_scale));
  }
  r.constraint_projection = f.boolean("constraint_projection", r.constraint_projection);
  if (r.constraint_projection) {
    const auto* device = robots::device_entry_of(r.model);
    require(device != nullptr && device->offers_constraint_projection, f, "constraint_projection",
            "is not offered by the " + r.model + "'s simulated device" + (device ? " (" + device->name + ")" : ""),
            "true");
  }
  f.finish();
  return r;
}

}  // namespace teleop::config
