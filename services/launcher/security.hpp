#pragma once
/// DDS Security for a run (docs/security.md): which identity may publish which topics. The
/// credentials (a CA, an identity per participant, signed governance and permissions) are made by
/// deploy/security/make-credentials from these grants (`teleop_launch --security-grants`).
#include <string>
#include <utility>
#include <vector>

#include "config/scenario.hpp"
#include "credentials.hpp"

namespace teleop::launcher {

/// Every identity of a run of `s` with the topics it may publish: each service, the launcher and
/// each host's agent (every identity may subscribe to every topic).
std::vector<std::pair<std::string, std::vector<std::string>>> security_grants(const config::Scenario& s);

}  // namespace teleop::launcher
