// Type evolution across builds (docs/hosts.md#builds): the message types are @appendable, so a
// host built from an older idl/teleop.idl and one built from a newer one (a member appended to
// JointState) still exchange samples, both ways, over real DDS between two processes.
#include "test_paths.hpp"
#include <gtest/gtest.h>

#include <future>
#include <regex>

#include "dds/env.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/reader.hpp"
#include "dds/topic.hpp"
#include "dds/writer.hpp"
#include "process.hpp"

namespace teleop::itest {
namespace {

using namespace std::chrono_literals;
constexpr int kDomain = 197;
constexpr const char* kTopic = "evolution/joint_state";

std::string peer(const std::string& args) { return (teleop::test_paths::bin_dir() / "type_evolution_peer_v2").string() + " " + args; }

TEST(TypeEvolution, ThisBuildReadsTheSamplesOfABuildWithAMemberAppended) {
  dds::use_default_config_if_unset();
  dds::Participant participant(kDomain);
  dds::Topic<teleop_msg_JointState> topic(participant, kTopic);
  dds::Reader<teleop_msg_JointState> reader(participant, topic, dds::qos_profile("telemetry"));
  auto newer = std::async(std::launch::async, [] { return run_command(peer("pub " + std::to_string(kDomain) + " 5")); });
  std::vector<teleop_msg_JointState> got;
  const auto deadline = std::chrono::steady_clock::now() + 15s;
  while (got.size() < 5 && std::chrono::steady_clock::now() < deadline) {
    reader.wait_for_data(100ms);
    reader.take_each([&](const teleop_msg_JointState& s, const dds::SampleMeta&) { got.push_back(s); });
  }
  const auto writer_run = newer.get();
  EXPECT_EQ(writer_run.exit_code, 0) << writer_run.output;
  ASSERT_EQ(got.size(), 5u) << "no samples from the newer build: " << writer_run.output;
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_STREQ(got[i].robot_id, "evolution");
    EXPECT_EQ(got[i].sequence_number, i + 1);
    EXPECT_EQ(got[i].joint_count, 3);
    EXPECT_DOUBLE_EQ(got[i].position[0], static_cast<double>(i + 1));
  }
}

TEST(TypeEvolution, ABuildWithAMemberAppendedReadsThisBuildsSamplesWithTheMemberZero) {
  dds::use_default_config_if_unset();
  dds::Participant participant(kDomain + 1);
  dds::Topic<teleop_msg_JointState> topic(participant, kTopic);
  dds::Writer<teleop_msg_JointState> writer(participant, topic, dds::qos_profile("telemetry"));
  auto newer = std::async(std::launch::async,
                          [] { return run_command(peer("sub " + std::to_string(kDomain + 1) + " 3 15")); });
  ASSERT_TRUE(writer.wait_for_readers(1, 15s)) << "the newer build's reader never matched";
  for (int i = 1; i <= 3; ++i) {
    teleop_msg_JointState s{};
    std::strcpy(s.robot_id, "evolution");
    s.sequence_number = static_cast<unsigned long long>(i);
    s.joint_count = 3;
    s.position[0] = 10.0 * i;
    writer.write(s);
  }
  const auto reader_run = newer.get();
  ASSERT_EQ(reader_run.exit_code, 0) << reader_run.output;
  for (int i = 1; i <= 3; ++i)
    EXPECT_NE(reader_run.output.find("got seq=" + std::to_string(i) + " joint_count=3 pos0=" + std::to_string(10 * i) +
                                     " appended=0"),
              std::string::npos)
        << reader_run.output;
}

}  // namespace
}  // namespace teleop::itest
