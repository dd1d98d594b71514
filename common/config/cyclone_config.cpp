#include "config/cyclone_config.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <sstream>

namespace teleop::config {

bool is_ipv4_address(const std::string& address) {
  in_addr a{};
  return ::inet_pton(AF_INET, address.c_str(), &a) == 1;
}

std::string cyclone_config_xml(const std::vector<HostConfig>& hosts, const std::string& host,
                               const std::string& origin) {
  const auto self = std::find_if(hosts.begin(), hosts.end(), [&](const HostConfig& h) { return h.name == host; });
  if (self == hosts.end()) throw ScenarioError(origin + ": hosts." + host + ": no such host in the scenario");
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- Cyclone DDS configuration of host '" << host << "', generated from " << origin << " (docs/hosts.md).\n"
    << "     Unicast discovery to every host of the run; each participant takes the next free index,\n"
    << "     one UDP port pair each, so up to 30 participants per host. -->\n"
    << "<CycloneDDS xmlns=\"https://cdds.io/config\">\n"
    << "  <Domain Id=\"any\">\n"
    << "    <General>\n";
  if (is_ipv4_address(self->address))
    x << "      <Interfaces><NetworkInterface address=\"" << self->address << "\"/></Interfaces>\n";
  x << "      <AllowMulticast>false</AllowMulticast>\n"
    << "    </General>\n"
    << "    <Discovery>\n"
    << "      <ParticipantIndex>auto</ParticipantIndex>\n"
    << "      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>\n"
    << "      <Peers>\n";
  for (const auto& h : hosts) x << "        <Peer address=\"" << h.address << "\"/>\n";
  x << "      </Peers>\n"
    << "    </Discovery>\n"
    << "  </Domain>\n"
    << "</CycloneDDS>\n";
  return x.str();
}

}  // namespace teleop::config
