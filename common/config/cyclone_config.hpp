#pragma once
/// The Cyclone DDS configuration of one host of a run over several hosts (docs/hosts.md#network),
/// generated from the scenario's `hosts:`: unicast discovery to every host's address (no multicast
/// needed), the host's own interface chosen by its address. A user's CYCLONEDDS_URI still wins:
/// the launcher and the agents only use this when it is unset.
#include <string>
#include <vector>

#include "config/scenario.hpp"

namespace teleop::config {

/// The XML for `host` (a name in `hosts`), whose peers are every host's address. A host whose
/// address is a DNS name (e.g. a compose service) leaves the interface to Cyclone. Throws
/// ScenarioError if `host` is not in `hosts`.
std::string cyclone_config_xml(const std::vector<HostConfig>& hosts, const std::string& host,
                               const std::string& origin);

/// True if `address` is a dotted IPv4 address (else a DNS name).
bool is_ipv4_address(const std::string& address);

}  // namespace teleop::config
