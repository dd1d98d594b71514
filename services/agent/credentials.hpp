#pragma once
/// DDS Security credentials of one participant (docs/security.md): the Cyclone configuration
/// fragment <dir>/<identity>.security.xml that deploy/security/make-credentials writes, and how a
/// process gets it. Used by the launcher and the host agents for themselves and their services.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace teleop::agent {

/// Identity of the launcher, and of the agent on host `host`; a service's identity is its name.
inline constexpr const char* kLauncherIdentity = "launcher";
std::string agent_identity(const std::string& host);

/// The file that gives `identity` its credentials: <dir>/<identity>.security.xml.
std::filesystem::path security_fragment(const std::filesystem::path& dir, const std::string& identity);

/// `base_uri` (a CYCLONEDDS_URI value, "" for Cyclone's defaults) with the identity's fragment appended.
std::string secured_uri(const std::string& base_uri, const std::filesystem::path& dir, const std::string& identity);

/// The first identity in `identities` whose fragment is missing from `dir`, as a message naming the
/// file and how to make it; nothing if all are there.
std::optional<std::string> missing_credentials(const std::filesystem::path& dir, const std::vector<std::string>& identities);

}  // namespace teleop::agent
