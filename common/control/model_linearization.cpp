#include "control/model_linearization.hpp"

#include <stdexcept>

#include "robots/robot_model.hpp"
#include "robots/spm4b.hpp"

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

std::vector<std::string> linearizable_models() {
  auto names = robots::known_robot_models();
  names.push_back("spm4b");
  return names;
}

LinearModel linearize_named(const std::string& name, const std::vector<double>& q0, const std::vector<double>& dq0,
                            std::vector<double>& tau0) {
  if (name == "spm4b") {
    const robots::spm4b::Parameters p;
    require_size(q0, 3, "q0", name);
    require_size(dq0, 3, "dq0", name);
    if (tau0.empty()) tau0.assign(3, 0.0);
    require_size(tau0, 3, "tau0", name);
    const robots::spm4b::Active theta0 = to_eigen(q0);
    const auto at0 = robots::spm4b::solve_passive(p, theta0, robots::spm4b::reference_passive(p));
    if (!at0.converged)
      throw std::invalid_argument("the 4B-SPM does not assemble at q0 (Newton from the reference posture: residual " +
                                  std::to_string(at0.residual) + " m^2)");
    const robots::spm4b::Passive guess = at0.x;
    const DynamicsFunction f = [&p, guess](const VectorXd& x, const VectorXd& u) {
      const robots::spm4b::Active theta = x.head<3>();
      const robots::spm4b::Active dtheta = x.tail<3>();
      const auto passive = robots::spm4b::solve_passive(p, theta, guess);
      if (!passive.converged) throw std::invalid_argument("the 4B-SPM lost assembly near q0");
      VectorXd dx(6);
      dx << dtheta, robots::spm4b::forward_dynamics(p, robots::spm4b::join(theta, passive.x), dtheta,
                                                     robots::spm4b::Active(u));
      return dx;
    };
    VectorXd x0(6);
    x0 << to_eigen(q0), to_eigen(dq0);
    return linearize(f, x0, to_eigen(tau0));
  }
  const auto known = robots::known_robot_models();
  if (std::find(known.begin(), known.end(), name) == known.end())
    throw std::invalid_argument("unknown model '" + name + "' (known: " + joined(linearizable_models()) + ")");
  const auto model = robots::make_robot_model(name);
  const auto n = static_cast<std::size_t>(model->dof());
  require_size(q0, n, "q0", name);
  require_size(dq0, n, "dq0", name);
  const JointVector q = to_eigen(q0);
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
