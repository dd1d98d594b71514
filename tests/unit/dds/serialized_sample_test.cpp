// decode_serialized (dds/topic_types.hpp) and DynamicWriter (dds/dynamic_reader.hpp) against real Cyclone DDS: a sample
// taken serialized by a RawReader decodes to the sample written, bit for bit; a DynamicWriter
// republishes a decoded sample that a typed reader takes unchanged; truncated, corrupt and foreign
// bytes are refused with a reason and leave the output sample as it was; a RawReader wakes a DataWaiter.
#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>
#include <thread>
#include <vector>

#include "dds/raw_reader.hpp"
#include "dds/dynamic_reader.hpp"
#include "dds/wait.hpp"
#include "dds_fixtures.hpp"

namespace teleop::dds::test {
namespace {

/// The serialized form of `sample`, as a RawReader takes it off a real writer.
template <class T>
std::vector<std::byte> serialize_over_dds(const T& sample) {
  td::Participant p(test_domain(), unique_partition());
  const auto& type = *td::find_topic_type(td::TopicTraits<T>::type_name);
  td::Topic<T> topic(p, "serialized/topic");
  td::Writer<T> writer(p, topic, td::qos_profile("control_reliable"));
  td::RawReader raw(p, type, "serialized/topic", td::qos_profile("control_reliable"));
  EXPECT_TRUE(writer.wait_for_readers(1, kDiscoveryTimeout));
  writer.write(sample, 123);
  std::vector<std::byte> out;
  for (int i = 0; i < 200 && out.empty(); ++i) {
    raw.take_each([&](const td::RawSampleView& s) { out.assign(s.data.begin(), s.data.end()); });
    if (out.empty()) std::this_thread::sleep_for(10ms);
  }
  return out;
}

TEST(SerializedSample, DecodesWhatCycloneSerializedBitForBit) {
  const auto written = make_joint_state(42);
  const auto bytes = serialize_over_dds(written);
  ASSERT_GT(bytes.size(), 4U);
  EXPECT_EQ(std::to_integer<int>(bytes[1]), 0x09) << "an @appendable struct travels as D_CDR2 little-endian";
  const auto& type = *td::find_topic_type("teleop::msg::JointState");
  teleop_msg_JointState decoded{};
  ASSERT_EQ(td::decode_serialized(type, bytes, &decoded), std::nullopt);
  EXPECT_EQ(std::memcmp(&decoded, &written, sizeof decoded), 0);
  EXPECT_EQ(td::encode_serialized(type, &written), bytes) << "encoding differs from Cyclone's own";
  teleop_msg_TaskState task{};
  std::strncpy(task.robot_id, "a-longer-robot-name", sizeof task.robot_id - 1);
  task.position[1] = 0.25;
  EXPECT_EQ(td::encode_serialized(*td::find_topic_type("teleop::msg::TaskState"), &task), serialize_over_dds(task));
}

// A RawReader has no Reader's listener: the DataWaiter installs its own, and only one may.
TEST(SerializedSample, ARawReaderWakesADataWaiter) {
  td::Participant p(test_domain(), unique_partition());
  const auto& type = *td::find_topic_type("teleop::msg::JointState");
  td::Topic<teleop_msg_JointState> topic(p, "serialized/topic");
  td::Writer<teleop_msg_JointState> writer(p, topic, td::qos_profile("control_reliable"));
  td::RawReader raw(p, type, "serialized/topic", td::qos_profile("control_reliable"));
  {
    td::DataWaiter waiter;
    waiter.add(raw.handle(), "serialized/topic");
    td::DataWaiter second;
    EXPECT_THROW(second.add(raw.handle(), "serialized/topic"), std::logic_error);
    ASSERT_TRUE(writer.wait_for_readers(1, kDiscoveryTimeout));
    EXPECT_FALSE(waiter.wait(0ns));
    writer.write(make_joint_state(5), 123);
    ASSERT_TRUE(waiter.wait(5s));
    std::size_t taken = 0;
    raw.take_each([&](const td::RawSampleView&) { ++taken; });
    EXPECT_EQ(taken, 1u);
    EXPECT_FALSE(waiter.wait(100ms));
  }
  td::DataWaiter next;  // the first one's listener is gone with it
  next.add(raw.handle(), "serialized/topic");
  writer.write(make_joint_state(6), 124);
  EXPECT_TRUE(next.wait(5s));
}

TEST(SerializedSample, RefusesTruncatedCorruptAndForeignBytesWithAReason) {
  const auto bytes = serialize_over_dds(make_joint_state(7));
  const auto& type = *td::find_topic_type("teleop::msg::JointState");
  teleop_msg_JointState out{};
  out.sequence_number = 99;
  const auto refused = [&](std::vector<std::byte> b) {
    const auto why = td::decode_serialized(type, b, &out);
    EXPECT_EQ(out.sequence_number, 99U) << "a refused sample must not be written out";
    return why.value_or("");
  };
  EXPECT_NE(refused({}).find("encapsulation header"), std::string::npos);
  EXPECT_NE(refused(std::vector<std::byte>(bytes.begin(), bytes.begin() + 20)).find("not a valid teleop::msg::JointState"),
            std::string::npos);
  auto bad_id = bytes;
  bad_id[1] = std::byte{0x05};
  EXPECT_NE(refused(bad_id).find("encapsulation identifier"), std::string::npos);
  // The robot id's length (after the 4-byte header and the 4-byte DHEADER) runs past the sample.
  auto long_string = bytes;
  long_string[8] = std::byte{0xff};
  long_string[9] = std::byte{0xff};
  EXPECT_NE(refused(long_string).find("not a valid"), std::string::npos);
  // (A shorter sample of another @appendable type may decode: its missing members read as 0, the
  // type evolution rule of idl/teleop.idl. Which type a recorded topic has is its channel's schema.)
}

TEST(SerializedSample, DynamicWriterRepublishesADecodedSampleToATypedReader) {
  const auto written = make_joint_state(5);
  const auto bytes = serialize_over_dds(written);
  const auto& type = *td::find_topic_type("teleop::msg::JointState");
  teleop_msg_JointState decoded{};
  ASSERT_EQ(td::decode_serialized(type, bytes, &decoded), std::nullopt);

  td::Participant p(test_domain(), unique_partition());
  td::Topic<teleop_msg_JointState> topic(p, "replayed/topic");
  td::Reader<teleop_msg_JointState> reader(p, topic, td::qos_profile("control_reliable"));
  td::DynamicWriter writer(p, type, "replayed/topic", td::qos_profile("control_reliable"));
  ASSERT_TRUE(writer.wait_for_readers(1, std::chrono::nanoseconds(kDiscoveryTimeout).count()));
  const uint64_t before = p.topic_writes("replayed/topic").written;
  writer.write(&decoded, 777);
  ASSERT_TRUE(reader.wait_for_data(kDiscoveryTimeout));
  teleop_msg_JointState taken{};
  td::SampleMeta meta;
  ASSERT_TRUE(reader.take_latest(taken, &meta));
  EXPECT_STREQ(taken.robot_id, written.robot_id);
  EXPECT_EQ(taken.sequence_number, written.sequence_number);
  EXPECT_EQ(taken.source_time_ns, written.source_time_ns);
  EXPECT_EQ(taken.joint_count, written.joint_count);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(taken.position[i], written.position[i]) << i;
    EXPECT_EQ(taken.velocity[i], written.velocity[i]) << i;
    EXPECT_EQ(taken.effort[i], written.effort[i]) << i;
  }
  EXPECT_EQ(meta.source_timestamp_ns, 777);
  EXPECT_EQ(p.topic_writes("replayed/topic").written, before + 1) << "lockstep counts a dynamic writer's samples too";
}

}  // namespace
}  // namespace teleop::dds::test

int main(int argc, char** argv) {
  teleop::dds::use_default_config_if_unset();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
