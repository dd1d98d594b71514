#include "dds_run_control.hpp"

#include <algorithm>
#include <cstring>

#include <map>

#include "config/lockstep_graph.hpp"
#include "dds/participant.hpp"
#include "dds/reader.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/topic.hpp"
#include "dds/writer.hpp"

namespace teleop::launcher {
namespace {

class DdsRunControl final : public RunControlPublisher {
 public:
  DdsRunControl(std::uint32_t domain, const std::string& partition)
      : participant_(domain, partition),
        topic_(participant_, kRunControlTopic),
        writer_(participant_, topic_, dds::qos_profile("run_control")),
        clock_topic_(participant_, config::kLockstepClockTopic),
        clock_reader_(participant_, clock_topic_, dds::qos_profile("lockstep_clock")) {}

  void start(const std::string& run_id, std::int64_t start_time_ns, double duration_s) override {
    write(run_id, teleop_msg_RUN_START, start_time_ns, duration_s);
    start_time_ns_ = start_time_ns;
    duration_s_ = duration_s;
  }

  void stop(const std::string& run_id) override {
    write(run_id, teleop_msg_RUN_STOP, start_time_ns_, duration_s_);
  }

  std::vector<ServiceTick> lockstep_ticks() override {
    clock_reader_.take_each([&](const teleop_msg_LockstepClock& c, const dds::SampleMeta&) {
      auto& t = ticks_[std::string(c.service, strnlen(c.service, sizeof c.service))];
      t.tick_time_ns = std::max(t.tick_time_ns, c.tick_time_ns);
      t.finished = t.finished || c.finished;
    });
    std::vector<ServiceTick> out;
    for (const auto& [name, t] : ticks_) out.push_back({name, t.tick_time_ns, t.finished});
    return out;
  }

 private:
  void write(const std::string& run_id, teleop_msg_RunCommand cmd, std::int64_t start_ns, double duration_s) {
    teleop_msg_RunControl s{};
    const std::size_t n = std::min(run_id.size(), sizeof(s.run_id) - 1);
    std::memcpy(s.run_id, run_id.data(), n);
    s.run_id[n] = '\0';
    s.command = cmd;
    s.start_time_ns = start_ns;
    s.duration_s = duration_s;
    writer_.write(s);
  }

  dds::Participant participant_;
  dds::Topic<teleop_msg_RunControl> topic_;
  dds::Writer<teleop_msg_RunControl> writer_;
  /// Every lockstep service's clock (a reader of the topic the services pace each other by).
  dds::Topic<teleop_msg_LockstepClock> clock_topic_;
  dds::Reader<teleop_msg_LockstepClock> clock_reader_;
  struct Tick {
    std::int64_t tick_time_ns = 0;
    bool finished = false;
  };
  std::map<std::string, Tick> ticks_;
  std::int64_t start_time_ns_ = 0;
  double duration_s_ = 0.0;
};

}  // namespace

std::unique_ptr<RunControlPublisher> make_dds_run_control(std::uint32_t domain, const std::string& partition) {
  return std::make_unique<DdsRunControl>(domain, partition);
}

}  // namespace teleop::launcher
