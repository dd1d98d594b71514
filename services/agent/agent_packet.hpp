#pragma once
/// The host agent protocol without DDS (docs/hosts.md): the packets the launcher and the agents
/// exchange (one AgentMessage sample each, dds_agent_transport.hpp), the transport they go
/// through, and the splitting and reassembly of files into parts.
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/enum_names.hpp"

namespace teleop::agent {

/// Partition of the agent protocol in the run's domain.
inline constexpr const char* kAgentPartition = "teleop.agents";
inline constexpr const char* kCommandTopic = "agent/command";  ///< launcher -> agents
inline constexpr const char* kEventTopic = "agent/event";      ///< agents -> launcher
/// Liveness both ways (HELLO, HEARTBEAT), best effort: a dead peer never blocks it.
inline constexpr const char* kHeartbeatTopic = "agent/heartbeat";
/// Bytes of a file per packet (AgentMessage.data).
inline constexpr std::size_t kPartBytes = 16384;

/// What a packet is (AgentMessageKind in idl/teleop.idl, same order).
enum class Kind { hello, begin, sync, file, spawn, spawned, line, exited, heartbeat, stop, fetch, fetched, end, error };
constexpr auto enum_names(Kind) {
  return std::array{EnumName{Kind::hello, "hello"},         EnumName{Kind::begin, "begin"},
                    EnumName{Kind::sync, "sync"},           EnumName{Kind::file, "file"},
                    EnumName{Kind::spawn, "spawn"},         EnumName{Kind::spawned, "spawned"},
                    EnumName{Kind::line, "line"},           EnumName{Kind::exited, "exited"},
                    EnumName{Kind::heartbeat, "heartbeat"}, EnumName{Kind::stop, "stop"},
                    EnumName{Kind::fetch, "fetch"},         EnumName{Kind::fetched, "fetched"},
                    EnumName{Kind::end, "end"},             EnumName{Kind::error, "error"}};
}

/// END's data key: true when the launcher received every file of the FETCH the agent answered, so that
/// the agent may delete its run folder (absent or false: the agent keeps it).
inline constexpr const char* kEndFilesReceived = "files_received";
/// BEGIN's answer's data key: the agent's run folder (where the run's files wait until fetched).
inline constexpr const char* kBeginRunFolder = "dir";

/// HELLO and HEARTBEAT: liveness, sent best effort (the rest is reliable and keeps all).
constexpr bool is_liveness(Kind k) { return k == Kind::hello || k == Kind::heartbeat; }

/// One message of the protocol. `host` is the addressee of a command, the sender of an event.
struct Packet {
  std::string host;
  std::string run_id;
  Kind kind = Kind::hello;
  int64_t seq = 0;
  int64_t t1_ns = 0, t2_ns = 0, t3_ns = 0;  ///< sync only
  std::string service;
  std::string name;  ///< file only: path relative to the run folder
  uint32_t part = 0, parts = 1;
  std::string data;  ///< JSON text, a protocol line, or a file part (<= kPartBytes)
};

/// Sends and receives packets (the DDS one: dds_agent_transport.hpp; tests use an in-memory one).
class Transport {
 public:
  virtual ~Transport() = default;
  /// Sends one packet; numbers it (seq) if it has none.
  virtual void send(Packet p) = 0;
  /// The packets that arrived, waiting up to `timeout_ms` for the first.
  virtual std::vector<Packet> receive(int timeout_ms) = 0;
};

/// The packets that carry file `path` as `name` (at least one, also for an empty file). Throws
/// std::runtime_error naming the file if it cannot be read.
std::vector<Packet> file_packets(const std::filesystem::path& path, const std::string& name, const Packet& header);

/// Reassembles files from their parts under a folder. A part that would leave the folder (an absolute
/// name, or one with "..") or that contradicts an earlier part is refused with a message.
class FileAssembler {
 public:
  explicit FileAssembler(std::filesystem::path root) : root_(std::move(root)) {}
  /// Takes one part; returns the file's path once its last part is in, nothing before. Throws
  /// std::runtime_error naming the file on a bad name, an inconsistent part or a write error.
  std::optional<std::filesystem::path> add(const Packet& p);
  [[nodiscard]] std::size_t files_written() const { return files_; }
  [[nodiscard]] std::size_t bytes_written() const { return bytes_; }
  /// Names of files with some parts but not all.
  [[nodiscard]] std::vector<std::string> incomplete() const;

 private:
  struct Pending {
    uint32_t parts = 0;
    std::map<uint32_t, std::string> got;
  };
  std::filesystem::path root_;
  std::map<std::string, Pending> pending_;
  std::size_t files_ = 0, bytes_ = 0;
};

/// True if `name` is a relative path without "..", "." or empty segments.
bool is_safe_relative_name(const std::string& name);

}  // namespace teleop::agent
