// The scenario's hosts: block and the services' host: key (docs/hosts.md), and the per-host Cyclone
// DDS configuration generated from them.
#include <gtest/gtest.h>

#include <string>

#include "base_scenario.hpp"
#include "config/cyclone_config.hpp"
#include "config/scenario.hpp"

namespace teleop::config {
namespace {

using test_data::edited;
using test_data::kBase;

const std::string kHosts = "\nhosts:\n  h1: {address: 10.77.0.1}\n  h2: {address: 10.77.0.2, clock_offset_s: 0.05}\n";

/// kBase with `hosts` and the controller placed on `controller_host`.
std::string placed(const std::string& hosts = kHosts, const std::string& controller_host = "h2") {
  return edited("  controller:\n    kind: controller\n",
                "  controller:\n    host: " + controller_host + "\n    kind: controller\n", kBase + hosts);
}

using HostsConfigTest = test_data::ScenarioFileTest;

TEST_F(HostsConfigTest, WithoutHostsEveryServiceIsLocal) {
  const auto s = load_scenario(write(kBase));
  EXPECT_TRUE(s.hosts.empty());
  for (const auto& svc : s.services) EXPECT_EQ(svc.host, "") << svc.name;
  EXPECT_EQ(s.services_on("").size(), s.services.size());
}

TEST_F(HostsConfigTest, HostsAndPlacementAreRead) {
  const auto s = load_scenario(write(placed()));
  ASSERT_EQ(s.hosts.size(), 2u);
  EXPECT_EQ(s.hosts[0].name, "h1");
  EXPECT_EQ(s.hosts[1].address, "10.77.0.2");
  EXPECT_DOUBLE_EQ(s.hosts[1].clock_offset_s, 0.05);
  EXPECT_DOUBLE_EQ(s.host("h1").clock_offset_s, 0.0);
  EXPECT_EQ(s.service("controller").host, "h2");
  ASSERT_EQ(s.services_on("h2").size(), 1u);
  EXPECT_EQ(s.services_on("h2").front()->name, "controller");
  EXPECT_EQ(s.services_on("").size(), 2u) << "station and plant stay on the launcher's host";
  EXPECT_THROW(s.host("h9"), ScenarioError);
}

TEST_F(HostsConfigTest, BadHostsNameTheField) {
  expect_error(placed(kHosts, "h7"), "services.controller.host", "names no host of the scenario's hosts section (h1, h2)", "h7");
  expect_error(edited("  controller:\n    kind: controller\n", "  controller:\n    host: h1\n    kind: controller\n"),
               "services.controller.host", "the scenario has no hosts section", "h1");
  expect_error(placed("\nhosts:\n  h1: {address: 10.77.0.1}\n  h2: {address: 10.77.0.1}\n"), "hosts.h2.address",
               "also the address of host 'h1'", "10.77.0.1");
  expect_error(placed("\nhosts:\n  h1: {address: 10.77.0.1}\n  h2: {address: 10.77.0.300}\n"), "hosts.h2.address",
               "IPv4 address or a DNS name", "10.77.0.300");
  expect_error(placed("\nhosts:\n  h1: {address: 'a b'}\n  h2: {address: x}\n"), "hosts.h1.address",
               "IPv4 address or a DNS name", "a b");
  expect_error(placed("\nhosts:\n  h1: {address: 10.77.0.1}\n  h2: {address: 10.77.0.2, clock_offset_s: 11}\n"),
               "hosts.h2.clock_offset_s", "[-10, 10]", "11");
  expect_error(placed("\nhosts:\n  h1: {address: 10.77.0.1}\n  'h 2': {address: 10.77.0.2}\n", "h1"), "hosts.h 2",
               "a host name is 1..31 characters", "h 2");
  expect_error(placed("\nhosts:\n  h1: {address: 10.77.0.1}\n  h2: {address: 10.77.0.2, ofset: 1}\n"), "hosts.h2.ofset",
               "unknown", "");
  expect_error(placed("\nhosts:\n  h1: {address: 10.77.0.1}\n  h2: {}\n"), "hosts.h2.address", "required", "");
}

TEST(CycloneConfig, PeersAreEveryHostAndTheInterfaceIsTheHostsAddress) {
  const std::vector<HostConfig> hosts{{"h1", "10.77.0.1", 0.0}, {"h2", "10.77.0.2", 0.0}, {"web", "station-host", 0.0}};
  const auto xml = cyclone_config_xml(hosts, "h2", "lab.yaml");
  EXPECT_NE(xml.find("<NetworkInterface address=\"10.77.0.2\"/>"), std::string::npos) << xml;
  for (const char* peer : {"10.77.0.1", "10.77.0.2", "station-host"})
    EXPECT_NE(xml.find(std::string("<Peer address=\"") + peer + "\"/>"), std::string::npos) << peer << "\n" << xml;
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  // A host known by a DNS name (a compose service) leaves the interface to Cyclone.
  EXPECT_EQ(cyclone_config_xml(hosts, "web", "lab.yaml").find("NetworkInterface"), std::string::npos);
  EXPECT_THROW(cyclone_config_xml(hosts, "h3", "lab.yaml"), ScenarioError);
}

}  // namespace
}  // namespace teleop::config
