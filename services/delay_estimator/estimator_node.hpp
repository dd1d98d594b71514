#pragma once
/// DDS wiring of the delay estimator: per link, one DelayProbe per tick (and one clock probe every
/// `clock_probe_every` ticks), DelayReply taken on a receiving thread, one DelayEstimate per link
/// and tick on `delay/estimate`, one CSV row per tick.
#include <atomic>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "delay_estimator/estimator_core.hpp"
#include "dds/impaired_reader.hpp"
#include "dds/link_impairment.hpp"
#include "dds/reader.hpp"
#include "dds/topic.hpp"
#include "dds/writer.hpp"
#include "runtime/csv_recorder.hpp"
#include "runtime/service_main.hpp"

namespace teleop::delay_estimator {

class EstimatorNode final : public runtime::ServiceNode {
 public:
  explicit EstimatorNode(runtime::ServiceContext& ctx);
  ~EstimatorNode() override;
  void require_matches(dds::MatchWaiter& waiter) override;
  runtime::TickStatus tick(const runtime::Tick& tick) override;
  nlohmann::json finish() override;

 private:
  struct Link {
    const config::ProbedLinkConfig* cfg;
    std::unique_ptr<LinkDelayEstimator> core;
    /// Latency of the reverse path (the return reader's impairment), applied to replies.
    std::unique_ptr<dds::DelayLine<teleop_msg_DelayReply>> return_line;
    teleop_msg_DelayProbe probe{};
    teleop_msg_DelayEstimate estimate{};
    DelayEstimate last;
  };

  void receive();  // the reply thread (real time)
  /// A reply taken from the reader at `now_ns` (run clock): straight to on_reply, or into its
  /// link's return line.
  void take_reply(const teleop_msg_DelayReply& reply, const dds::SampleMeta& meta, int64_t now_ns);
  void release_replies(int64_t now_ns);
  /// `t4_ns`: when the reply arrived, on the application clock.
  void on_reply(const teleop_msg_DelayReply& reply, int64_t t4_ns);
  int64_t app_now_ns() const;
  Link* find(const char* link_name);

  const config::ServiceConfig& cfg_;
  int64_t clock_offset_ns_;
  int responders_ = 0;
  dds::Topic<teleop_msg_DelayProbe> probe_topic_;
  dds::Topic<teleop_msg_DelayReply> reply_topic_;
  dds::Topic<teleop_msg_DelayEstimate> estimate_topic_;
  dds::Writer<teleop_msg_DelayProbe> probe_writer_;
  dds::ImpairedReader<teleop_msg_DelayReply> reply_reader_;
  dds::Writer<teleop_msg_DelayEstimate> estimate_writer_;
  bool lockstep_;
  std::vector<Link> links_;
  std::mutex mutex_;  // links_[i].core: written by the reply thread, read by the tick
  std::atomic<bool> stop_{false};
  std::thread receiver_;
  std::atomic<int64_t> foreign_replies_{0}, unknown_link_replies_{0};
  std::unique_ptr<runtime::CsvRecorder> log_;
};

}  // namespace teleop::delay_estimator
