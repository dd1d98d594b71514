// teleop_linearize: prints the linearised A and B of a model at an operating point as JSON.
//   teleop_linearize --model spm4b --q 0,0,0
//   teleop_linearize --model phantom_omni --q 0,0.1,0 --dq 0,0,0      (tau0 default: G(q0))
#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <iostream>
#include <stdexcept>

#include "control/model_linearization.hpp"

int main(int argc, char** argv) {
  std::string model;
  std::vector<double> q0, dq0, tau0;
  CLI::App app{"Linearises dx/dt = [dq; ddq(q, dq, tau)] of a model at (q0, dq0, tau0) by central differences and "
               "prints {model, q0, dq0, tau0, n_states, n_inputs, A, B} as JSON (x = [q; dq], u = tau).",
               "teleop_linearize"};
  std::string known;
  for (const auto& n : teleop::control::linearizable_models()) known += (known.empty() ? "" : ", ") + n;
  app.add_option("--model", model, "model name (" + known + ")")->required();
  app.add_option("--q", q0, "operating point q0 [rad], comma separated")->required()->delimiter(',');
  app.add_option("--dq", dq0, "joint velocity dq0 [rad/s] (default: zeros)")->delimiter(',');
  app.add_option("--tau", tau0, "input tau0 [N m] (default: the torque holding q0 at rest)")->delimiter(',');
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (dq0.empty()) dq0.assign(q0.size(), 0.0);
  try {
    std::cout << teleop::control::linearization_report(model, q0, dq0, tau0).dump(2) << std::endl;
  } catch (const std::invalid_argument& e) {
    std::cerr << "teleop_linearize: " << e.what() << std::endl;
    return 2;
  }
  return 0;
}
