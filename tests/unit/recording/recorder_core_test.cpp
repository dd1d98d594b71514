#include "recorder/recorder_core.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "recording/mcap_reader.hpp"

namespace teleop::recorder {
namespace {

TEST(RecorderCore, OneSchemaPerTypeOneChannelPerTopicAndWriterSequencesPerChannel) {
  const auto file = std::filesystem::temp_directory_path() / ("teleop_recorder_core_" + std::to_string(::getpid()) + ".mcap");
  {
    recording::McapWriter w(file);
    RecorderCore core(w, "module teleop {};");
    const ChannelSpec a{"master/measured_cp", "teleop::msg::TaskState", "aa", "run"};
    const ChannelSpec b{"slave/measured_cp", "teleop::msg::TaskState", "bb", "run"};
    const ChannelSpec c{"lockstep/clock", "teleop::msg::LockstepClock", "cc", "run"};
    const ChannelSpec c2{"lockstep/clock", "teleop::msg::LockstepClock", "dd", "run"};
    const std::vector<std::byte> data(40, std::byte{1});
    EXPECT_EQ(core.channel(a), core.channel(a));
    EXPECT_NE(core.channel(c), core.channel(c2));
    for (int i = 0; i < 10; ++i) {
      core.record(core.channel(a), 1'000'000'000 + i * 1'000'000, 0, data);
      core.record(core.channel(b), 1'000'000'000 + i * 1'000'000, 0, data);
    }
    core.record(core.channel(c), 1'000'000'000, 0, data);
    core.record(core.channel(c2), 1'009'000'000, 0, data);
    const auto s = core.summary();
    EXPECT_EQ(s["messages"], 22);
    EXPECT_EQ(s["topics"]["master/measured_cp"]["messages"], 10);
    EXPECT_EQ(s["topics"]["lockstep/clock"]["channels"], 2);
    EXPECT_NEAR(s["topics"]["master/measured_cp"]["bytes_per_s"].get<double>(), 400 / 0.009, 1e-6);
    w.close();
  }
  std::vector<uint32_t> sequences;  // of channel 0
  const auto r = recording::read_mcap(file, {}, [&](const auto&, const recording::McapMessageView& m) {
    if (m.channel_id == 0) sequences.push_back(m.sequence);
  });
  EXPECT_EQ(r.records.at(recording::Opcode::schema), 2U * 2);   // two types, data section and summary
  EXPECT_EQ(r.records.at(recording::Opcode::channel), 4U * 2);  // four (topic, writer) channels
  ASSERT_EQ(sequences.size(), 10U);
  for (uint32_t i = 0; i < 10; ++i) EXPECT_EQ(sequences[i], i);
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace teleop::recorder
