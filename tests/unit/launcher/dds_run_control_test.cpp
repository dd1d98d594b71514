// The DDS RunControl publisher against a real reader: a service that joins late still gets START
// (transient local), then STOP; another run's partition sees nothing.
#include "dds_run_control.hpp"

#include <unistd.h>

#include <chrono>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "dds/env.hpp"
#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/reader.hpp"
#include "dds/topic.hpp"
#include "launcher.hpp"

using namespace teleop;
using namespace std::chrono_literals;

namespace {

std::vector<teleop_msg_RunControl> take_all(dds::Reader<teleop_msg_RunControl>& r, std::chrono::milliseconds wait) {
  std::vector<teleop_msg_RunControl> out;
  if (r.wait_for_data(wait)) r.take_each([&](const teleop_msg_RunControl& s, const dds::SampleMeta&) { out.push_back(s); });
  return out;
}

}  // namespace

TEST(DdsRunControl, LateReaderGetsStartThenStop) {
  dds::use_default_config_if_unset();
  const int domain = launcher::default_domain(static_cast<int>(::getpid()));
  const std::string run_id = "rc_test-" + std::to_string(::getpid());
  auto pub = launcher::make_dds_run_control(static_cast<std::uint32_t>(domain), run_id);
  pub->start(run_id, 1'234'567'890'123'456'789, 12.5);

  // The "service" joins after START was written.
  dds::Participant p(static_cast<std::uint32_t>(domain), run_id);
  dds::Topic<teleop_msg_RunControl> topic(p, launcher::kRunControlTopic);
  dds::Reader<teleop_msg_RunControl> reader(p, topic, dds::qos_profile("run_control"));
  dds::Participant other_p(static_cast<std::uint32_t>(domain), run_id + "-other");
  dds::Topic<teleop_msg_RunControl> other_topic(other_p, launcher::kRunControlTopic);
  dds::Reader<teleop_msg_RunControl> other(other_p, other_topic, dds::qos_profile("run_control"));

  const auto got = take_all(reader, 5s);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(std::string(got[0].run_id), run_id);
  EXPECT_EQ(got[0].command, teleop_msg_RUN_START);
  EXPECT_EQ(got[0].start_time_ns, 1'234'567'890'123'456'789);
  EXPECT_EQ(got[0].duration_s, 12.5);

  pub->stop(run_id);
  const auto stop = take_all(reader, 5s);
  ASSERT_EQ(stop.size(), 1u);
  EXPECT_EQ(stop[0].command, teleop_msg_RUN_STOP);

  EXPECT_TRUE(take_all(other, 300ms).empty()) << "another partition must not see this run";
}
