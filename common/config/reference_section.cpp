// The `reference` sections of stations: task space (circle, step, csv) and joint space (step, ramp, csv).
#include "config/fields.hpp"
#include "config/sections.hpp"

#include <filesystem>

namespace teleop::config {

/// The path of a reference CSV in `file`, resolved relative to the scenario's folder; it must exist.
std::filesystem::path reference_file(Fields& f, const std::filesystem::path& scenario_dir) {
  std::filesystem::path file = f.string("file");
  if (file.is_relative()) file = scenario_dir / file;
  std::error_code ec;  // exists() without it throws on a name too long for the file system
  require(std::filesystem::is_regular_file(file, ec), f, "file", "file does not exist (or is no regular file)", file.string());
  const auto bytes = std::filesystem::file_size(file, ec);
  require(!ec && bytes <= kMaxReferenceCsvBytes, f, "file",
          "is larger than " + std::to_string(kMaxReferenceCsvBytes) + " bytes (the station reads it whole)",
          ec ? file.string() : std::to_string(bytes) + " bytes");
  return file;
}

ReferenceConfig parse_reference(Fields f, const std::filesystem::path& scenario_dir) {
  ReferenceConfig r;
  using T = ReferenceConfig::Type;
  r.type = enum_field<T>(f, "type", "reference type");
  if (r.type == T::circle) {
    r.center_m = f.vector3("center_m", Vector3::Zero());
    r.radius_m = f.number("radius_m");
    require(r.radius_m > 0, f, "radius_m", "must be > 0", fmt_num(r.radius_m));
    r.period_s = f.number("period_s");
    require(r.period_s > 0, f, "period_s", "must be > 0", fmt_num(r.period_s));
    r.plane = f.string("plane", r.plane);
    require(r.plane == "xz" || r.plane == "xy" || r.plane == "yz", f, "plane", "must be xz, xy or yz", r.plane);
  } else if (r.type == T::step) {
    r.step_start_m = f.vector3("start_m", Vector3::Zero());
    r.step_target_m = f.vector3("target_m", Vector3::Zero());
    r.step_time_s = f.number("time_s", r.step_time_s);
    require(r.step_time_s >= 0, f, "time_s", "must be >= 0", fmt_num(r.step_time_s));
  } else {
    r.csv_path = reference_file(f, scenario_dir);
  }
  f.finish();
  return r;
}

/// The `reference` block of a joint-space station commanding `robot` (its `space` key already read).
JointReferenceConfig parse_joint_reference(Fields f, const RobotConfig& robot, const std::filesystem::path& scenario_dir) {
  JointReferenceConfig r;
  r.type = enum_field<JointReferenceConfig::Type>(f, "type", "joint reference type");
  if (r.type != JointReferenceConfig::Type::csv) {
    r.start_rad = joint_positions(f, "start", robot.model, robot.initial_q);
    r.target_rad = joint_positions(f, "target", robot.model);
    r.time_s = f.number("time_s", r.time_s);
    require(r.time_s >= 0, f, "time_s", "must be >= 0 s", fmt_num(r.time_s));
    if (r.type == JointReferenceConfig::Type::ramp) {
      r.duration_s = f.number("duration_s");
      require(r.duration_s > 0, f, "duration_s", "must be > 0 s", fmt_num(r.duration_s));
    }
  } else {
    r.csv_path = reference_file(f, scenario_dir);
  }
  f.finish();
  return r;
}

}  // namespace teleop::config
