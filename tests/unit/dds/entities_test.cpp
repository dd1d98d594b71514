// Value semantics of the RAII entities and the message string helpers.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "dds/all.hpp"
#include "dds/serialized_size.hpp"
#include "dds_fixtures.hpp"

using namespace std::chrono_literals;
using namespace teleop::dds::test;
namespace td = teleop::dds;

// ---- value semantics and helpers ------------------------------------------------------------

static_assert(!std::is_copy_constructible_v<td::Participant>);
static_assert(std::is_nothrow_move_constructible_v<td::Participant>);
static_assert(!std::is_copy_constructible_v<td::Writer<teleop_msg_JointState>>);
static_assert(std::is_move_constructible_v<td::Writer<teleop_msg_JointState>>);
static_assert(!std::is_copy_constructible_v<td::Reader<teleop_msg_JointState>>);
static_assert(std::is_move_constructible_v<td::Reader<teleop_msg_JointState>>);
static_assert(td::MessageType<teleop_msg_RunControl>);
static_assert(!td::MessageType<int>);

TEST(Entities, MovedReaderStillReceives) {
  td::Participant p(test_domain(), unique_partition());
  td::Topic<teleop_msg_JointState> t(p, "master/measured_js");
  td::Writer<teleop_msg_JointState> w(p, t, td::qos_profile("control"));
  std::vector<td::Reader<teleop_msg_JointState>> readers;
  readers.emplace_back(p, t, td::qos_profile("control"));
  readers.emplace_back(p, t, td::qos_profile("control"));  // reallocation moves readers[0]
  ASSERT_TRUE(w.wait_for_readers(2, kDiscoveryTimeout));
  w.write(make_joint_state(3));
  for (auto& r : readers) {
    ASSERT_TRUE(r.wait_for_data(5s));
    teleop_msg_JointState got{};
    ASSERT_TRUE(r.take_latest(got));
    EXPECT_EQ(got.sequence_number, 3u);
  }
}

TEST(MessageUtil, SetStringFitsOrThrows) {
  teleop_msg_JointState s{};
  td::set_string(s.robot_id, "master");
  EXPECT_EQ(td::get_string(s.robot_id), "master");
  EXPECT_THROW(td::set_string(s.robot_id, std::string(32, 'x')), std::invalid_argument);
  td::set_string(s.robot_id, std::string(31, 'y'));
  EXPECT_EQ(td::get_string(s.robot_id).size(), 31u);
}

// ---- serialized_size ------------------------------------------------------------------------

// XCDR2 of an @appendable JointState: DHEADER 4 + robot_id (4-byte length + characters + NUL, padded
// to 4) + sequence_number 8 + source_time_ns 8 + joint_count 1 (padded to 4) + 3 * 7 doubles 168.
TEST(Entities, SerializedSizeOfJointStateFollowsXcdr2) {
  td::Participant p(test_domain(), unique_partition());
  teleop_msg_JointState s{};
  td::set_string(s.robot_id, "puppet");  // 6 characters + NUL = 7, padded to 8
  EXPECT_EQ(td::serialized_size(p, s), 4u + (4 + 8) + 8 + 8 + 4 + 168);
  td::set_string(s.robot_id, "a_much_longer_robot_id");  // 22 + NUL = 23, padded to 24
  EXPECT_EQ(td::serialized_size(p, s), 4u + (4 + 24) + 8 + 8 + 4 + 168);
}
