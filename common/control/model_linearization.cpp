#include "control/model_linearization.hpp"

#include <nlohmann/json.hpp>

#include <stdexcept>

#include "robots/robot_model.hpp"

namespace teleop::control {

namespace {
std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

void require_size(const std::vector<double>& v, std::size_t n, const char* what, const std::string& model) {
  if (v.size() != n)
    throw std::invalid_argument(std::string(what) + " needs " + std::to_string(n) + " values for model '" + model +
                                "' (got " + std::to_string(v.size()) + ")");
}

VectorXd to_eigen(const std::vector<double>& v) { return Eigen::Map<const VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())); }
}  // namespace

std::vector<std::string> linearizable_models() { return robots::known_robot_models(); }

LinearModel linearize_named(const std::string& name, const std::vector<double>& q0, const std::vector<double>& dq0,
                            std::vector<double>& tau0) {
  const auto known = robots::known_robot_models();
  if (std::find(known.begin(), known.end(), name) == known.end())
    throw std::invalid_argument("unknown model '" + name + "' (known: " + joined(linearizable_models()) + ")");
  const auto model = robots::make_robot_model(name);
  const auto n = static_cast<std::size_t>(model->dof());
  require_size(q0, n, "q0", name);
  require_size(dq0, n, "dq0", name);
  const JointVector q = to_eigen(q0);
  // The 4B-SPM has no model where it does not assemble or is singular (NaN there).
  if (!model->mass_matrix(q).allFinite())
    throw std::invalid_argument("model '" + name + "' is not defined at q0 (the mechanism does not assemble there, or is singular)");
  if (tau0.empty()) {
    const JointVector g = model->gravity(q);
    tau0.assign(g.data(), g.data() + g.size());
  }
  require_size(tau0, n, "tau0", name);
  return linearize(*model, q, to_eigen(dq0), to_eigen(tau0));
}

nlohmann::json linearization_report(const std::string& name, const std::vector<double>& q0,
                                    const std::vector<double>& dq0, std::vector<double> tau0) {
  const LinearModel lin = linearize_named(name, q0, dq0, tau0);
  nlohmann::json j = to_json(lin.A, lin.B);
  j["model"] = name;
  j["q0"] = q0;
  j["dq0"] = dq0;
  j["tau0"] = tau0;
  return j;
}

}  // namespace teleop::control
