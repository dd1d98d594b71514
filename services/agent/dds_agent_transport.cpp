#include "dds_agent_transport.hpp"

#include <algorithm>
#include <cstring>

#include "dds/participant.hpp"
#include "dds/qos_profiles.hpp"
#include "dds/reader.hpp"
#include "dds/topic.hpp"
#include "dds/wait.hpp"
#include "dds/writer.hpp"

namespace teleop::agent {
namespace {

template <std::size_t N>
void copy_text(char (&dst)[N], const std::string& src) {
  const std::size_t n = std::min(src.size(), N - 1);
  std::memcpy(dst, src.data(), n);
  dst[n] = '\0';
}

template <std::size_t N>
std::string text_of(const char (&src)[N]) {
  return std::string(src, ::strnlen(src, N));
}

class DdsTransport final : public Transport {
 public:
  DdsTransport(uint32_t domain, Side side)
      : participant_(domain, kAgentPartition),
        command_(participant_, kCommandTopic),
        event_(participant_, kEventTopic),
        heartbeat_(participant_, kHeartbeatTopic),
        writer_(participant_, side == Side::launcher ? command_ : event_, dds::qos_profile("agent")),
        reader_(participant_, side == Side::launcher ? event_ : command_, dds::qos_profile("agent")),
        heartbeat_writer_(participant_, heartbeat_, dds::qos_profile("agent_heartbeat")),
        heartbeat_reader_(participant_, heartbeat_, dds::qos_profile("agent_heartbeat")),
        own_side_(side) {
    sample_ = std::make_unique<teleop_msg_AgentMessage>();
    waiter_.add(reader_.handle(), reader_.topic_name());
    waiter_.add(heartbeat_reader_.handle(), heartbeat_reader_.topic_name());
  }

  void send(Packet p) override {
    if (p.seq == 0) p.seq = ++seq_;
    auto& s = *sample_;
    std::memset(&s, 0, sizeof s);
    copy_text(s.host, p.host);
    copy_text(s.run_id, p.run_id);
    s.kind = static_cast<teleop_msg_AgentMessageKind>(p.kind);
    s.seq = p.seq;
    s.t1_ns = p.t1_ns;
    s.t2_ns = p.t2_ns;
    s.t3_ns = p.t3_ns;
    copy_text(s.service, p.service);
    copy_text(s.name, p.name);
    s.part = p.part;
    s.parts = p.parts;
    s.length = static_cast<uint32_t>(std::min(p.data.size(), sizeof s.data));
    std::memcpy(s.data, p.data.data(), s.length);
    // Liveness goes best effort: it never blocks behind a peer that died with samples unacknowledged.
    if (is_liveness(p.kind)) heartbeat_writer_.write(s);
    else writer_.write(s);
  }

  std::vector<Packet> receive(int timeout_ms) override {
    std::vector<Packet> out;
    auto convert = [&](const teleop_msg_AgentMessage& s, const dds::SampleMeta&) {
        Packet p;
        p.host = text_of(s.host);
        p.run_id = text_of(s.run_id);
        p.kind = static_cast<Kind>(s.kind);
        p.seq = s.seq;
        p.t1_ns = s.t1_ns;
        p.t2_ns = s.t2_ns;
        p.t3_ns = s.t3_ns;
        p.service = text_of(s.service);
        p.name = text_of(s.name);
        p.part = s.part;
        p.parts = s.parts;
        p.data.assign(reinterpret_cast<const char*>(s.data), std::min<std::size_t>(s.length, sizeof s.data));
        out.push_back(std::move(p));
    };
    auto take = [&] {
      reader_.take_each(convert);
      // The heartbeat topic carries both sides' liveness: only the other side's counts.
      heartbeat_reader_.take_each([&](const teleop_msg_AgentMessage& s, const dds::SampleMeta& m) {
        const bool from_agent = static_cast<Kind>(s.kind) == Kind::hello;
        if (from_agent == (own_side_ == Side::launcher)) convert(s, m);
      });
    };
    take();
    if (out.empty() && timeout_ms > 0 && waiter_.wait(std::chrono::milliseconds(timeout_ms))) take();
    return out;
  }

 private:
  dds::Participant participant_;
  dds::Topic<teleop_msg_AgentMessage> command_;
  dds::Topic<teleop_msg_AgentMessage> event_;
  dds::Topic<teleop_msg_AgentMessage> heartbeat_;
  dds::Writer<teleop_msg_AgentMessage> writer_;
  dds::Reader<teleop_msg_AgentMessage> reader_;
  dds::Writer<teleop_msg_AgentMessage> heartbeat_writer_;
  dds::Reader<teleop_msg_AgentMessage> heartbeat_reader_;
  Side own_side_;
  dds::DataWaiter waiter_;
  std::unique_ptr<teleop_msg_AgentMessage> sample_;  // 16 kB: off the stack
  int64_t seq_ = 0;
};

}  // namespace

std::unique_ptr<Transport> make_dds_transport(uint32_t domain, Side side) {
  return std::make_unique<DdsTransport>(domain, side);
}

}  // namespace teleop::agent
