#pragma once
/// Process environment for Cyclone DDS: which configuration file the domain is created from.
#include <string>

namespace teleop::dds {

/// Absolute path of the repository's loopback-only configuration (deploy/cyclonedds/loopback.xml),
/// fixed at build time.
const std::string& default_config_path();

/// Sets CYCLONEDDS_URI=file://<path> unless CYCLONEDDS_URI is already set (a user's choice wins).
/// Must be called before the first Participant of the process is created: Cyclone reads the
/// variable once per domain. Returns true if it set the variable.
bool use_default_config_if_unset(const std::string& path = default_config_path());

}  // namespace teleop::dds
