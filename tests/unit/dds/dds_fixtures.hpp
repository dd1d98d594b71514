#pragma once
// Shared pieces of the test_dds files: a writer/reader pair on one topic and a filled JointState.
#include <chrono>
#include <cstdint>
#include <cstring>
#include <string>

#include "dds/all.hpp"
#include "dds_test_util.hpp"  // tests/unit/common

namespace teleop::dds::test {

namespace td = teleop::dds;
using namespace std::chrono_literals;
using teleop::test::test_domain;
using teleop::test::unique_partition;

inline constexpr auto kDiscoveryTimeout = 10s;

template <class T>
struct Link {
  td::Topic<T> topic;
  td::Writer<T> writer;
  td::Reader<T> reader;
  Link(td::Participant& p, const std::string& name, const std::string& profile = "control_reliable")
      : topic(p, name),
        writer(p, topic, td::qos_profile(profile)),
        reader(p, topic, td::qos_profile(profile)) {}
};

inline teleop_msg_JointState make_joint_state(uint64_t seq) {
  teleop_msg_JointState s{};
  std::strncpy(s.robot_id, "master", sizeof s.robot_id - 1);
  s.sequence_number = seq;
  s.source_time_ns = 1'700'000'000'000'000'000LL + static_cast<int64_t>(seq);
  s.joint_count = 3;
  for (int i = 0; i < 7; ++i) {
    s.position[i] = 0.1 * i + static_cast<double>(seq);
    s.velocity[i] = -0.2 * i;
    s.effort[i] = 1e-3 * i + 0.5;
  }
  return s;
}

}  // namespace teleop::dds::test
