// The `hosts:` block (docs/hosts.md): the machines of a run over several hosts.
#include <algorithm>
#include <cctype>

#include "config/cyclone_config.hpp"
#include "config/fields.hpp"
#include "config/sections.hpp"

namespace teleop::config {
namespace {

bool is_host_name(const std::string& s) {
  return !s.empty() && s.size() <= kMaxHostNameLength && std::all_of(s.begin(), s.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.';
  });
}

/// An IPv4 address, or a DNS name (letters, digits, '-', '.'), <= 63 characters.
bool is_address(const std::string& s) {
  if (s.empty() || s.size() > 63) return false;
  const bool digits_and_dots =
      std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) || c == '.'; });
  if (digits_and_dots) return is_ipv4_address(s);
  return std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isalnum(c) || c == '-' || c == '.'; }) &&
         s.front() != '-' && s.front() != '.';
}

}  // namespace

std::vector<HostConfig> parse_hosts(Fields f) {
  std::vector<HostConfig> hosts;
  f.limit_entries("hosts");
  for (const auto& name : f.keys()) {
    if (!is_host_name(name))
      f.fail(f.child_path(name), "a host name is 1.." + std::to_string(kMaxHostNameLength) +
                                     " characters of A-Z a-z 0-9 _ - .", name);
    auto h = f.entry(name);
    HostConfig host;
    host.name = name;
    host.address = h.string("address");
    require(is_address(host.address), h, "address", "must be an IPv4 address or a DNS name", host.address);
    for (const auto& other : hosts)
      if (other.address == host.address)
        h.fail(h.child_path("address"), "is also the address of host '" + other.name + "'", host.address);
    host.clock_offset_s = h.number("clock_offset_s", host.clock_offset_s);
    require(std::abs(host.clock_offset_s) <= 10, h, "clock_offset_s", "must be in [-10, 10] s",
            fmt_num(host.clock_offset_s));
    h.finish();
    hosts.push_back(std::move(host));
  }
  f.finish();
  if (hosts.empty()) f.fail("hosts", "must name at least one host (or leave the block out: all services local)", "");
  return hosts;
}

}  // namespace teleop::config
