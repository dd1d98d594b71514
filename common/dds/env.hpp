#pragma once
/// Process environment for Cyclone DDS: which configuration file the domain is created from. The one
/// place of that default for the services, the launcher and the tests.
#include <cstddef>
#include <string>

namespace teleop::dds {

/// Absolute path of the loopback-only configuration: in an installed tree the copy under
/// P/share/teleop/cyclonedds/ (found from the executable's folder, P/bin), else the repository's
/// deploy/cyclonedds/loopback.xml (its path fixed at build time).
const std::string& default_config_path();

/// The configuration a run uses when CYCLONEDDS_URI is unset: $TELEOP_CYCLONEDDS_CONFIG (made
/// absolute) if set, else default_config_path().
std::string config_path();

/// Sets CYCLONEDDS_URI=file://<path> unless CYCLONEDDS_URI is already set (a user's choice wins).
/// Must be called before the first Participant of the process is created: Cyclone reads the
/// variable once per domain; child processes inherit it. Returns true if it set the variable.
bool use_default_config_if_unset(const std::string& path = config_path());

/// Receive buffer of each of Cyclone's receive threads [bytes] (its default: 1 MiB). Received messages
/// wait in it until delivered; ours are a few hundred bytes, and Cyclone adds a buffer when one is
/// full. A ring the receive thread walks through, so in time all of it is resident.
inline constexpr std::size_t kReceiveBufferBytes = 256 * 1024;

/// Sizes Cyclone for a service (docs/time.md, "Memory"): its threads that its configuration names
/// (gc, recv, tev, dq.builtins, dq.user, lease) get `stack_bytes` of stack, its receive buffers
/// kReceiveBufferBytes. A fragment of its configuration put before CYCLONEDDS_URI's sources, so
/// that a user's own file can still set them. Call after use_default_config_if_unset() and before
/// the first Participant. Returns true if it set the variable.
bool use_service_sizing(std::size_t stack_bytes);

/// The configuration fragment of use_service_sizing().
std::string service_sizing_config(std::size_t stack_bytes);

/// The value of CYCLONEDDS_URI now ("" if unset), for run logs.
std::string config_uri();

}  // namespace teleop::dds
