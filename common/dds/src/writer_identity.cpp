// The USER_DATA identity of a service's writers and the per-reader check of who may feed it.
#include <algorithm>
#include <charconv>
#include <vector>

#include "dds/writer_filter.hpp"
#include "dds/writer_identity.hpp"

namespace teleop::dds {

namespace {

constexpr std::string_view kPrefix = "teleop/1 ";

std::string without_spaces(std::string s) {
  for (auto& c : s)
    if (c == ' ' || c == '\t' || c == '\n') c = '_';
  return s;
}

}  // namespace

std::string WriterIdentity::to_user_data() const {
  return std::string(kPrefix) + "run=" + without_spaces(run) + " service=" + without_spaces(service) +
         " host=" + without_spaces(host) + " pid=" + std::to_string(pid);
}

std::optional<WriterIdentity> parse_writer_identity(std::string_view text) {
  if (text.substr(0, kPrefix.size()) != kPrefix) return std::nullopt;
  text.remove_prefix(kPrefix.size());
  WriterIdentity id;
  bool have_pid = false;
  while (!text.empty()) {
    const auto end = std::min(text.find(' '), text.size());
    const std::string_view field = text.substr(0, end);
    text.remove_prefix(std::min(end + 1, text.size()));
    const auto eq = field.find('=');
    if (eq == std::string_view::npos) return std::nullopt;
    const std::string_view key = field.substr(0, eq);
    const std::string_view value = field.substr(eq + 1);
    if (key == "run") id.run = value;
    else if (key == "service") id.service = value;
    else if (key == "host") id.host = value;
    else if (key == "pid") {
      const auto [p, ec] = std::from_chars(value.data(), value.data() + value.size(), id.pid);
      if (ec != std::errc() || p != value.data() + value.size()) return std::nullopt;
      have_pid = true;
    }
  }
  if (id.run.empty() || id.service.empty() || id.host.empty() || !have_pid) return std::nullopt;
  return id;
}

std::optional<std::string> why_foreign(const ExpectedWriter& expected, const WriterAnnouncement& announced) {
  if (!announced.identity)
    return announced.user_data.empty() ? "announces no teleop identity"
                                       : "announces no teleop identity (user data '" + announced.user_data + "')";
  const auto& id = *announced.identity;
  if (id.run != expected.run) return "of another run ('" + id.run + "', expected '" + expected.run + "')";
  if (!expected.service.empty() && id.service != expected.service)
    return "of another service ('" + id.service + "', expected '" + expected.service + "')";
  return std::nullopt;
}

std::string describe_foreign_writer(const std::string& topic, const ForeignWriter& w) {
  const auto& a = w.announced;
  std::string text = "rejecting the samples of a foreign writer on '" + topic + "': host " +
                     (a.host.empty() ? "unknown" : a.host) + ", process " + (a.process.empty() ? "unknown" : a.process);
  if (a.pid != 0) text += " (pid " + std::to_string(a.pid) + ")";
  if (a.identity) text += ", service '" + a.identity->service + "'";
  return text + ": " + w.reason;
}

}  // namespace teleop::dds
