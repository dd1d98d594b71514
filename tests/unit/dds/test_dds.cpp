// Tests of teleop_dds against real Cyclone DDS. Every test binary uses its own domain id (from the
// pid) and every test its own partition, so parallel ctest runs do not see each other. This file:
// errors, transient-local data across processes, the environment, and main() of test_dds (the
// other components' tests are in their own *_test.cpp files of this folder).
//
// This file (with common/dds) may include <dds/dds.h>: the error test uses the C API's return codes.
#include <dds/dds.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "dds/all.hpp"
#include "dds_fixtures.hpp"
#include "dds_test_util.hpp"  // tests/unit/common

using namespace std::chrono_literals;
using namespace teleop::dds::test;
namespace td = teleop::dds;

// ---- errors ---------------------------------------------------------------------------------

TEST(DdsError, MessageNamesOperationCodeAndLocation) {
  try {
    td::check(DDS_RETCODE_BAD_PARAMETER, "dds_create_writer(topic 'slave/servo_jf')");
    FAIL() << "no throw";
  } catch (const td::DdsError& e) {
    EXPECT_EQ(e.code(), DDS_RETCODE_BAD_PARAMETER);
    const std::string msg = e.what();
    EXPECT_NE(msg.find("dds_create_writer(topic 'slave/servo_jf') failed: "), std::string::npos) << msg;
    EXPECT_NE(msg.find(dds_strretcode(DDS_RETCODE_BAD_PARAMETER)), std::string::npos) << msg;
    EXPECT_NE(msg.find("(rc=" + std::to_string(DDS_RETCODE_BAD_PARAMETER) + ")"), std::string::npos) << msg;
    EXPECT_NE(msg.find("test_dds.cpp:"), std::string::npos) << msg;
  }
  EXPECT_EQ(td::check(42, "positive passes through"), 42);
}

TEST(DdsError, BadDomainIdThrowsNamingTheOperation) {
  try {
    td::Participant p(999999);
    FAIL() << "participant on domain 999999 was created";
  } catch (const td::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("dds_create_participant(domain 999999"), std::string::npos)
        << e.what();
    EXPECT_LT(e.code(), 0);
  }
}

TEST(DdsError, TopicOnDeletedParticipantThrows) {
  td::Participant p(test_domain(), unique_partition());
  { td::Participant taken = std::move(p); }  // deletes the participant; p now holds no entity
  try {
    td::Topic<teleop_msg_JointState> t(p, "master/measured_js");
    FAIL() << "topic created on a deleted participant";
  } catch (const td::DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("dds_create_topic('master/measured_js'"), std::string::npos)
        << e.what();
  }
}

// ---- transient local and a second process (exercises deploy/cyclonedds/loopback.xml) ---------

namespace {

// Child mode: write one transient-local RunControl, wait for the parent's reader to acknowledge.
int run_child_writer(uint32_t domain, const std::string& partition) {
  try {
    td::Participant p(domain, partition);
    td::Topic<teleop_msg_RunControl> t(p, "run_control");
    td::Writer<teleop_msg_RunControl> w(p, t, td::qos_profile("run_control"));
    teleop_msg_RunControl rc{};
    std::strncpy(rc.run_id, "child-run", sizeof rc.run_id - 1);
    rc.command = teleop_msg_RUN_START;
    rc.start_time_ns = 111;
    rc.duration_s = 2.0;
    w.write(rc);  // before any reader exists: a late joiner must still get it
    if (!w.wait_for_readers(1, 20s)) return 3;
    if (!w.wait_for_acks(10s)) return 4;
    std::this_thread::sleep_for(200ms);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "child: %s\n", e.what());
    return 2;
  }
}

const char* g_self = nullptr;

}  // namespace

TEST(TransientLocal, LateJoinerGetsLatestRunControl) {
  td::Participant p(test_domain(), unique_partition());
  td::Topic<teleop_msg_RunControl> t(p, "run_control");
  td::Writer<teleop_msg_RunControl> w(p, t, td::qos_profile("run_control"));
  teleop_msg_RunControl first{};
  first.command = teleop_msg_RUN_START;
  first.start_time_ns = 1;
  teleop_msg_RunControl second = first;
  second.start_time_ns = 2;
  w.write(first);
  w.write(second);
  td::Reader<teleop_msg_RunControl> late(p, t, td::qos_profile("run_control"));
  ASSERT_TRUE(late.wait_for_data(5s));
  teleop_msg_RunControl got{};
  ASSERT_TRUE(late.take_latest(got));
  EXPECT_EQ(got.start_time_ns, 2);
}

TEST(TransientLocal, SecondProcessOverLoopbackConfig) {
  ASSERT_NE(g_self, nullptr);
  const std::string partition = unique_partition();
  const std::string domain = std::to_string(test_domain());
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::execl(g_self, g_self, "--child-writer", domain.c_str(), partition.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Give the child time to write before this reader exists: it must arrive as historical data.
  std::this_thread::sleep_for(300ms);
  td::Participant p(test_domain(), partition);
  td::Topic<teleop_msg_RunControl> t(p, "run_control");
  td::Reader<teleop_msg_RunControl> r(p, t, td::qos_profile("run_control"));
  const bool got_data = r.wait_for_data(15s);
  teleop_msg_RunControl got{};
  const bool taken = got_data && r.take_latest(got);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(taken) << "no RunControl from the child process (discovery over loopback failed?)";
  EXPECT_STREQ(got.run_id, "child-run");
  EXPECT_EQ(got.start_time_ns, 111);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(Env, UseDefaultConfigKeepsAnExistingValue) {
  const char* before = std::getenv("CYCLONEDDS_URI");
  ASSERT_NE(before, nullptr);  // main() set it
  const std::string saved = before;
  EXPECT_FALSE(td::use_default_config_if_unset("/nonexistent.xml"));
  EXPECT_EQ(std::string(std::getenv("CYCLONEDDS_URI")), saved);
}

TEST(Env, UseDefaultConfigSetsFileUriWhenUnset) {
  const std::string saved = std::getenv("CYCLONEDDS_URI");
  ::unsetenv("CYCLONEDDS_URI");
  const bool set = td::use_default_config_if_unset("/some/dir/cfg.xml");
  const char* now = std::getenv("CYCLONEDDS_URI");
  const std::string value = now != nullptr ? now : "";
  ::setenv("CYCLONEDDS_URI", saved.c_str(), 1);  // restore before any other test creates a domain
  EXPECT_TRUE(set);
  EXPECT_EQ(value, "file:///some/dir/cfg.xml");
  EXPECT_NE(td::default_config_path().find("deploy/cyclonedds/loopback.xml"), std::string::npos);
}

int main(int argc, char** argv) {
  td::use_default_config_if_unset();
  g_self = "/proc/self/exe";
  if (argc == 4 && std::string(argv[1]) == "--child-writer") {
    return run_child_writer(static_cast<uint32_t>(std::stoul(argv[2])), argv[3]);
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
