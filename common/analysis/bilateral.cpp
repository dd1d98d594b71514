// The bilateral analyser (docs/bilateral.md, "Metrics"): for each station with an operator and a
// feedback law, the position and force tracking of its pair, the energy the bilateral channel (both
// ports' controllers and the communication between them) generated, the contact's losses and the
// stiffness the operator felt against the environment's.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

#include "analysis/builtin_analysers.hpp"
#include "analysis/run_analysis.hpp"
#include "robots/robot_model.hpp"
#include "runfolder/schema.hpp"

namespace teleop::analysis {
namespace {
namespace rf = runfolder;
namespace csv = runfolder::csv;
using nlohmann::json;

/// The felt stiffness is fitted only over operator depths spanning at least this [m].
constexpr double kMinFitSpanM = 2e-3;

const config::ServiceConfig* follower_of(const config::Scenario& s, const config::StationConfig& st) {
  for (const auto& c : s.services)
    if (c.kind() == config::ServiceKind::controller && c.controller().reference_in.topic == st.measured_cp_topic) return &c;
  return nullptr;
}
const config::ServiceConfig* plant_of(const config::Scenario& s, const std::string& robot) {
  for (const auto& p : s.services)
    if (p.kind() == config::ServiceKind::plant && p.robot == robot) return &p;
  return nullptr;
}
Vector3 row3(const CsvTable& t, const char* const (&names)[3], std::size_t i) {
  return {t.col(names[0])[i], t.col(names[1])[i], t.col(names[2])[i]};
}
Vector3 vec3(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

/// Energy the slave's controller put into the slave beyond the gravity compensation of its model
/// (its port of the channel) [J]: a plant with an environment books it per period (its CSV's
/// port_out_j - port_in_j, the last row); for another, the sum of (tau - G(q)) . dq dt over its rows.
double slave_port_energy(const CsvTable& plant, const robots::RobotModel& model, double dt_s) {
  if (plant.has(csv::port_out_j) && plant.has(csv::port_in_j))
    return plant.rows() ? plant.col(csv::port_out_j)[plant.rows() - 1] - plant.col(csv::port_in_j)[plant.rows() - 1] : 0.0;
  const int n = model.dof();
  double e = 0;
  JointVector q(n), dq(n), tau(n);
  for (std::size_t i = 0; i < plant.rows(); ++i) {
    for (int j = 0; j < n; ++j) {
      q(j) = plant.col(csv::joint(csv::q, j))[i];
      dq(j) = plant.col(csv::joint(csv::dq, j))[i];
      tau(j) = plant.col(csv::joint(csv::tau, j))[i];
    }
    e += (tau - model.gravity(q)).dot(dq) * dt_s;
  }
  return e;
}

/// `j` as text with `digits` significant digits ("null" for a missing figure).
std::string fmt(const json& j, int digits = 3) {
  if (!j.is_number()) return "n/a";
  std::ostringstream o;
  o << std::setprecision(digits) << j.get<double>();
  return o.str();
}

/// The figures of one bilateral pair (`station` with its follower and the follower's plant).
json analyse_pair(const RunData& run, const config::ServiceConfig& station) {
  const auto& st = station.station();
  const auto* ctrl = follower_of(run.scenario, st);
  const auto* plant = ctrl ? plant_of(run.scenario, ctrl->robot) : nullptr;
  const CsvTable* ts = run.table(station.name);
  const CsvTable* tp = plant ? run.table(plant->name) : nullptr;
  json out{{"station", station.name}, {"law", st.feedback->law.type}};
  if (!ts || !tp || !plant) {
    out["error"] = "no CSV of the station and of the plant of its follower to read";
    return out;
  }
  out["plant"] = plant->name;
  const auto& fb = *st.feedback;
  const std::size_t n = std::min(ts->rows(), tp->rows());
  const double dt = 1.0 / plant->rate_hz, settle = run.scenario.analysis.settle_s;
  const json wall = run.loops.count(plant->name) ? member(run.loops.at(plant->name), "environment") : json();
  double pos2 = 0, force2 = 0, fe_sum = 0, fh_sum = 0, sxx = 0, sxy = 0, sx = 0, sy = 0;
  double d_min = 1e9, d_max = -1e9;  // the operator's depths the stiffness fit spans [m]
  std::size_t pos_n = 0, contact_n = 0, fit_n = 0, losses = 0;
  bool in_contact = false;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    const Vector3 target = fb.offset_m + fb.scale * row3(*ts, csv::tip_xyz, i);  // the master, mapped
    const Vector3 slave = row3(*tp, csv::tip_xyz, i);
    const Vector3 fe = tp->has(csv::env_fx) ? row3(*tp, csv::env_fxyz, i) : Vector3::Zero();
    const Vector3 fh = row3(*ts, csv::hand_fxyz, i);
    const bool touching = tp->has(csv::env_penetration_m) && tp->col(csv::env_penetration_m)[i] > 0;
    if (t >= settle) {
      pos2 += (slave - target).squaredNorm();
      ++pos_n;
    }
    if (touching) {
      force2 += (fh + fe).squaredNorm();  // transparency: the hand balances the environment
      fe_sum += fe.norm();
      fh_sum += fh.norm();
      ++contact_n;
    }
    if (wall.is_object() && wall.contains("point_m") && wall.contains("normal")) {
      const Vector3 normal = vec3(wall["normal"]);
      const double d_master = (vec3(wall["point_m"]) - target).dot(normal);  // the operator's depth
      if (in_contact && !touching && d_master > 0) ++losses;  // bounced off while still pressing
      if (d_master > 0 && t >= settle) {
        const double f = -fh.dot(normal) / fb.scale;  // the hand's push into the wall
        sx += d_master, sy += f, sxx += d_master * d_master, sxy += d_master * f;
        d_min = std::min(d_min, d_master), d_max = std::max(d_max, d_master);
        ++fit_n;
      }
    }
    in_contact = touching;
  }
  const auto model = robots::make_robot_model(run.scenario.robot(ctrl->robot).model);
  const double e_master = n ? ts->col(csv::fb_energy_j)[n - 1] : 0.0;
  const double e_slave = slave_port_energy(*tp, *model, dt);
  out["position_rms_mm"] = pos_n ? json(std::sqrt(pos2 / pos_n) * 1e3) : json();
  out["contact_s"] = contact_n * dt;
  out["force_error_rms_n"] = contact_n ? json(std::sqrt(force2 / contact_n)) : json();
  out["environment_force_mean_n"] = contact_n ? json(fe_sum / contact_n) : json();
  out["hand_force_mean_n"] = contact_n ? json(fh_sum / contact_n) : json();
  out["contact_losses"] = losses;
  const double det = fit_n * sxx - sx * sx;
  // A slope needs depths to fit over: a press held at one depth gives none (null).
  const bool spans = fit_n > 10 && det > 0 && d_max - d_min >= kMinFitSpanM;
  out["felt_stiffness_n_per_m"] = spans ? json((fit_n * sxy - sx * sy) / det) : json();
  out["wall_stiffness_n_per_m"] = member(wall, "stiffness_n_per_m");
  out["energy_master_port_j"] = e_master;
  out["energy_slave_port_j"] = e_slave;
  out["channel_energy_j"] = e_master + e_slave;
  return out;
}

}  // namespace

AnalyserEntry bilateral_analyser() {
  return {"bilateral", builtin_keys("bilateral"),
          [](const RunData& run, Summary& s) {
            json all = json::object();
            for (const auto& svc : run.scenario.services)
              if (svc.kind() == config::ServiceKind::station && svc.station().feedback)
                all[svc.name] = analyse_pair(run, svc);
            s.added["bilateral"] = all;
          },
          [](const Summary& s, json& out) {
            const auto it = s.added.find("bilateral");
            out[rf::summary::bilateral] = it == s.added.end() ? json::object() : it->second;
          },
          [](const Summary& s, std::ostream& o) {
            const auto it = s.added.find("bilateral");
            if (it == s.added.end()) return;
            for (const auto& [station, b] : it->second.items()) {
              if (!b.contains("channel_energy_j")) continue;
              o << "bilateral " << station << " (" << b["law"].get<std::string>() << "): position rms "
                << fmt(b["position_rms_mm"]) << " mm, contact " << fmt(b["contact_s"]) << " s, force error rms "
                << fmt(b["force_error_rms_n"]) << " N, felt stiffness " << fmt(b["felt_stiffness_n_per_m"])
                << " N/m (wall " << fmt(b["wall_stiffness_n_per_m"]) << "), contact losses " << b["contact_losses"]
                << ", channel energy " << fmt(b["channel_energy_j"], 4) << " J\n";
            }
          }};
}

}  // namespace teleop::analysis
