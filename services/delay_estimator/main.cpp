// teleop_delay_estimator: measures each configured link's delay by NTP-style probes and publishes
// one DelayEstimate per link. See estimator_core.hpp for the method and estimator_node.hpp for the
// topics.
#include "delay_estimator/estimator_node.hpp"

int main(int argc, char** argv) {
  return teleop::runtime::service_main(
      argc, argv, teleop::config::ServiceKind::delay_estimator,
      "Delay estimator: probes each configured link with time-stamped request/reply (NTP four-timestamp "
      "exchange) and publishes windowed round-trip, one-way and clock-offset estimates on delay/estimate.",
      [](teleop::runtime::ServiceContext& ctx) {
        return std::make_unique<teleop::delay_estimator::EstimatorNode>(ctx);
      });
}
