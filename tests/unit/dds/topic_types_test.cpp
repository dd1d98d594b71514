// The topic-type table generated from idl/teleop.idl (dds/topic_types.hpp): every type a service
// puts on a topic is in it with idlc's descriptor, and a sample's JSON has every member by its IDL
// name with its value.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstring>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "dds/topic_traits.hpp"
#include "dds/topic_types.hpp"
#include "test_paths.hpp"

namespace teleop::dds {
namespace {

template <class T>
void expect_listed() {
  const auto* t = find_topic_type(TopicTraits<T>::type_name);
  ASSERT_NE(t, nullptr) << TopicTraits<T>::type_name;
  EXPECT_EQ(t->descriptor, TopicTraits<T>::descriptor());
  EXPECT_EQ(t->sample_size, sizeof(T));
  EXPECT_STREQ(t->descriptor->m_typename, TopicTraits<T>::type_name);
  if constexpr (requires(T s) { s.source_time_ns; })
    EXPECT_EQ(t->source_time_offset, static_cast<std::ptrdiff_t>(offsetof(T, source_time_ns)));
  else
    EXPECT_EQ(t->source_time_offset, -1) << TopicTraits<T>::type_name << " has no source_time_ns";
}

TEST(TopicTypes, EveryTypeWithTraitsIsListedWithItsDescriptor) {
  expect_listed<teleop_msg_JointState>();
  expect_listed<teleop_msg_TaskState>();
  expect_listed<teleop_msg_JointEffortCommand>();
  expect_listed<teleop_msg_Wrench>();
  expect_listed<teleop_msg_JointEffort>();
  expect_listed<teleop_msg_OperatorConsole>();
  expect_listed<teleop_msg_ChannelPort>();
  expect_listed<teleop_msg_RunControl>();
  expect_listed<teleop_msg_DelayProbe>();
  expect_listed<teleop_msg_DelayReply>();
  expect_listed<teleop_msg_DelayEstimate>();
  expect_listed<teleop_msg_LockstepClock>();
  expect_listed<teleop_msg_AgentMessage>();
  EXPECT_EQ(topic_types().size(), 13u);  // the IDL's structs with a key; DelayStatistics and TopicCount are members
  EXPECT_EQ(find_topic_type("teleop::msg::DelayStatistics"), nullptr);
  EXPECT_EQ(find_topic_type("JointState"), nullptr);
}

TEST(TopicTypes, ASamplesJsonHasEveryMemberWithItsValue) {
  teleop_msg_JointState s{};
  std::strcpy(s.robot_id, "slave");
  s.sequence_number = 42;
  s.source_time_ns = -7;
  s.joint_count = 3;
  for (int i = 0; i < 7; ++i) s.position[i] = 0.5 * i;
  s.velocity[2] = -1.25;
  const auto j = find_topic_type("teleop::msg::JointState")->to_json(&s);
  EXPECT_EQ(j["robot_id"], "slave");
  EXPECT_EQ(j["sequence_number"], 42u);
  EXPECT_EQ(j["source_time_ns"], -7);
  EXPECT_EQ(j["joint_count"], 3);
  ASSERT_EQ(j["position"].size(), 7u);
  EXPECT_EQ(j["position"][6], 3.0);
  EXPECT_EQ(j["velocity"][2], -1.25);
  EXPECT_EQ(j.size(), 7u);  // robot_id, sequence_number, source_time_ns, joint_count, position, velocity, effort
}

TEST(TopicTypes, EnumsByNameNestedStructsAsObjectsPayloadsBySize) {
  teleop_msg_RunControl rc{};
  std::strcpy(rc.run_id, "r1");
  rc.command = teleop_msg_RUN_STOP;
  EXPECT_EQ(find_topic_type("teleop::msg::RunControl")->to_json(&rc)["command"], "RUN_STOP");
  teleop_msg_DelayEstimate e{};
  e.forward.p99_s = 0.25;
  e.forward.samples = 9;
  const auto je = find_topic_type("teleop::msg::DelayEstimate")->to_json(&e);
  EXPECT_EQ(je["forward"]["p99_s"], 0.25);
  EXPECT_EQ(je["forward"]["samples"], 9);
  static teleop_msg_AgentMessage a{};  // 16 kB: not on the stack
  a.length = 3;
  EXPECT_EQ(find_topic_type("teleop::msg::AgentMessage")->to_json(&a)["data"], "<16384 bytes>");
  teleop_msg_LockstepClock c{};
  c.topic_count = 1;
  std::strcpy(c.topics[0].topic, "slave/measured_js");
  c.topics[0].written = 5;
  const auto jc = find_topic_type("teleop::msg::LockstepClock")->to_json(&c);
  ASSERT_EQ(jc["topics"].size(), 8u);
  EXPECT_EQ(jc["topics"][0]["topic"], "slave/measured_js");
  EXPECT_EQ(jc["topics"][0]["written"], 5u);
}

TEST(TopicTypes, TheIdlTextIsTheSourcesWhole) {
  std::ifstream in(teleop::test_paths::source_dir() / "idl/teleop.idl");
  std::stringstream source;
  source << in.rdbuf();
  EXPECT_EQ(std::string(idl_text()), source.str() + "\n");  // the generator ends every line, the last too
}

}  // namespace
}  // namespace teleop::dds
