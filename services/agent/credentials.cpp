#include "credentials.hpp"

namespace teleop::agent {

std::string agent_identity(const std::string& host) { return "agent-" + host; }

std::filesystem::path security_fragment(const std::filesystem::path& dir, const std::string& identity) {
  return dir / (identity + ".security.xml");
}

std::string secured_uri(const std::string& base_uri, const std::filesystem::path& dir, const std::string& identity) {
  const std::string fragment = "file://" + std::filesystem::absolute(security_fragment(dir, identity)).string();
  return base_uri.empty() ? fragment : base_uri + "," + fragment;
}

std::optional<std::string> missing_credentials(const std::filesystem::path& dir, const std::vector<std::string>& identities) {
  for (const auto& id : identities) {
    const auto f = security_fragment(dir, id);
    if (!std::filesystem::exists(f))
      return "--security: no credentials for '" + id + "': " + f.string() +
             " does not exist (make them with deploy/security/make-credentials SCENARIO " + dir.string() + ")";
  }
  return std::nullopt;
}

}  // namespace teleop::agent
