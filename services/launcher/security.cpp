#include "security.hpp"

#include "agent_packet.hpp"
#include "config/lockstep_graph.hpp"
#include "run_control.hpp"

namespace teleop::launcher {

std::vector<std::pair<std::string, std::vector<std::string>>> security_grants(const config::Scenario& s) {
  std::vector<std::pair<std::string, std::vector<std::string>>> grants;
  grants.push_back({agent::kLauncherIdentity, {kRunControlTopic, agent::kCommandTopic, agent::kHeartbeatTopic}});
  for (const auto& h : s.hosts)
    grants.push_back({agent::agent_identity(h.name), {agent::kEventTopic, agent::kHeartbeatTopic}});
  for (const auto& svc : s.services) grants.push_back({svc.name, config::published_topics(s, svc)});
  return grants;
}

}  // namespace teleop::launcher
