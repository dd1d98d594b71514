// Every message type through real Cyclone DDS (one process, loopback) keeps every field.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "dds/all.hpp"
#include "dds_fixtures.hpp"

using namespace std::chrono_literals;
using namespace teleop::dds::test;
namespace td = teleop::dds;

// ---- round trips ----------------------------------------------------------------------------

TEST(RoundTrip, JointStatePreservesEveryField) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_JointState> link(p, "master/measured_js");
  ASSERT_TRUE(link.reader.wait_for_writers(1, kDiscoveryTimeout));
  const auto sent = make_joint_state(7);
  link.writer.write(sent);
  ASSERT_TRUE(link.reader.wait_for_data(5s));
  teleop_msg_JointState got{};
  ASSERT_TRUE(link.reader.take_latest(got));
  EXPECT_STREQ(got.robot_id, "master");
  EXPECT_EQ(got.sequence_number, sent.sequence_number);
  EXPECT_EQ(got.source_time_ns, sent.source_time_ns);
  EXPECT_EQ(got.joint_count, sent.joint_count);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(got.position[i], sent.position[i]);
    EXPECT_EQ(got.velocity[i], sent.velocity[i]);
    EXPECT_EQ(got.effort[i], sent.effort[i]);
  }
}

TEST(RoundTrip, TaskStatePreservesEveryField) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_TaskState> link(p, "master/measured_cp");
  ASSERT_TRUE(link.reader.wait_for_writers(1, kDiscoveryTimeout));
  teleop_msg_TaskState sent{};
  std::strncpy(sent.robot_id, "slave", sizeof sent.robot_id - 1);
  sent.sequence_number = 123456789012345ULL;
  sent.source_time_ns = -42;
  for (int i = 0; i < 3; ++i) {
    sent.position[i] = 0.01 * (i + 1);
    sent.velocity[i] = -0.5 * (i + 1);
  }
  link.writer.write(sent);
  ASSERT_TRUE(link.reader.wait_for_data(5s));
  teleop_msg_TaskState got{};
  ASSERT_TRUE(link.reader.take_latest(got));
  EXPECT_STREQ(got.robot_id, "slave");
  EXPECT_EQ(got.sequence_number, sent.sequence_number);
  EXPECT_EQ(got.source_time_ns, sent.source_time_ns);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(got.position[i], sent.position[i]);
    EXPECT_EQ(got.velocity[i], sent.velocity[i]);
  }
}

TEST(RoundTrip, JointEffortCommandPreservesEveryField) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_JointEffortCommand> link(p, "slave/servo_jf");
  ASSERT_TRUE(link.reader.wait_for_writers(1, kDiscoveryTimeout));
  teleop_msg_JointEffortCommand sent{};
  std::strncpy(sent.robot_id, "slave", sizeof sent.robot_id - 1);
  sent.sequence_number = 99;
  sent.source_time_ns = 1'000'000'123;
  sent.state_sequence_number = 98;
  sent.state_source_time_ns = 1'000'000'000;
  sent.joint_count = 7;
  for (int i = 0; i < 7; ++i) sent.effort[i] = 0.25 * i - 1.0;
  link.writer.write(sent);
  ASSERT_TRUE(link.reader.wait_for_data(5s));
  teleop_msg_JointEffortCommand got{};
  ASSERT_TRUE(link.reader.take_latest(got));
  EXPECT_STREQ(got.robot_id, "slave");
  EXPECT_EQ(got.sequence_number, sent.sequence_number);
  EXPECT_EQ(got.source_time_ns, sent.source_time_ns);
  EXPECT_EQ(got.state_sequence_number, sent.state_sequence_number);
  EXPECT_EQ(got.state_source_time_ns, sent.state_source_time_ns);
  EXPECT_EQ(got.joint_count, sent.joint_count);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(got.effort[i], sent.effort[i]);
}

TEST(RoundTrip, RunControlPreservesEveryField) {
  td::Participant p(test_domain(), unique_partition());
  Link<teleop_msg_RunControl> link(p, "run_control", "run_control");
  ASSERT_TRUE(link.reader.wait_for_writers(1, kDiscoveryTimeout));
  teleop_msg_RunControl sent{};
  std::strncpy(sent.run_id, "run-2026-12-14T00:00:00-abcdef", sizeof sent.run_id - 1);
  sent.command = teleop_msg_RUN_STOP;
  sent.start_time_ns = 1'765'000'000'000'000'000LL;
  sent.duration_s = 12.5;
  link.writer.write(sent);
  ASSERT_TRUE(link.reader.wait_for_data(5s));
  teleop_msg_RunControl got{};
  ASSERT_TRUE(link.reader.take_latest(got));
  EXPECT_STREQ(got.run_id, sent.run_id);
  EXPECT_EQ(got.command, teleop_msg_RUN_STOP);
  EXPECT_EQ(got.start_time_ns, sent.start_time_ns);
  EXPECT_EQ(got.duration_s, sent.duration_s);
}
