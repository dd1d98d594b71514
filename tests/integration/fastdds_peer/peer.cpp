// A participant of another DDS vendor, eProsima Fast DDS 2.9 (Debian's libfastrtps), with the types
// fastddsgen generated from idl/teleop.idl at build time: what the interop tests
// (tests/integration/interop_test.cpp) put beside a run.
//
//   fastdds_peer --domain D [--partition P] --read TOPIC --type TYPE [--seconds S] [--all] [--reliable]
//
// TYPE: JointState or TaskState (ours, teleop::msg), or ros2_JointState, ros2_PoseStamped or
// ros2_WrenchStamped (ROS 2's sensor_msgs/JointState, geometry_msgs/PoseStamped and WrenchStamped,
// from idl/ros2.idl: the ROS 2 mode's topics).
//   fastdds_peer --domain D [--partition P] --write TOPIC --type ros2_JointState --effort E0,E1,...
//                [--rate HZ] [--seconds S] [--nan-every K]
//
// writes sensor_msgs/JointState with those efforts (position and velocity empty: a ROS 2 controller's
// servo_jf) at HZ (default 1000), stamped with CLOCK_REALTIME; every K-th sample carries a NaN
// effort. Prints {"topic", "written", "matched"} at the end.
//
// With --all, every sample is printed as a JSON line {"sample": {...}} before the summary. With
// --reliable the reader is reliable and keeps all (for the ROS 2 mode's reliable writers): then a
// sample is lost only when the writer no longer had it to resend, and DDS reports it (SAMPLE_LOST).
//
// Reads TOPIC (best effort, as our `control` writers offer) in partition P (a '*' wildcard matches a
// run id) for S seconds, or until SIGINT/SIGTERM, over UDP on 127.0.0.1, finding Cyclone's participants through the
// unicast ports of participant indices 0..30 (deploy/cyclonedds/loopback.xml), and prints one JSON
// line: {"topic", "type", "matched" (writers matched at most), "samples", "lost" and "lost_after_first"
// (SAMPLE_LOST: samples the writer reported gone before this reader got them, in all and after the first
// sample taken), "first": {...}|null, "incompatible": [policy ids]}.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ros2_fastddsPubSubTypes.h"
#include "teleopPubSubTypes.h"

namespace {

using namespace eprosima::fastdds::dds;

std::atomic<bool> stop_requested{false};

std::string json_array(const double* v, int n) {
  std::ostringstream s;
  s.precision(17);
  s << "[";
  for (int i = 0; i < n; ++i) s << (i ? "," : "") << v[i];
  return s.str() + "]";
}

std::string to_json(const teleop::msg::JointState& m) {
  std::ostringstream s;
  s << "{\"robot_id\":\"" << m.robot_id() << "\",\"sequence_number\":" << m.sequence_number()
    << ",\"source_time_ns\":" << m.source_time_ns() << ",\"joint_count\":" << int(m.joint_count())
    << ",\"position\":" << json_array(m.position().data(), 7) << "}";
  return s.str();
}

std::string to_json(const teleop::msg::TaskState& m) {
  std::ostringstream s;
  s << "{\"robot_id\":\"" << m.robot_id() << "\",\"sequence_number\":" << m.sequence_number()
    << ",\"source_time_ns\":" << m.source_time_ns() << ",\"position\":" << json_array(m.position().data(), 3) << "}";
  return s.str();
}

std::string json_vector(const std::vector<double>& v) { return json_array(v.data(), static_cast<int>(v.size())); }

int64_t stamp_ns(const std_msgs::msg::dds_::Header_& h) {
  return static_cast<int64_t>(h.stamp_().sec_()) * 1'000'000'000 + h.stamp_().nanosec_();
}

std::string to_json(const sensor_msgs::msg::dds_::JointState_& m) {
  std::ostringstream s;
  s << "{\"stamp_ns\":" << stamp_ns(m.header_()) << ",\"frame_id\":\"" << m.header_().frame_id_() << "\",\"name\":[";
  for (std::size_t i = 0; i < m.name_().size(); ++i) s << (i ? "," : "") << "\"" << m.name_()[i] << "\"";
  s << "],\"position\":" << json_vector(m.position_()) << ",\"velocity\":" << json_vector(m.velocity_())
    << ",\"effort\":" << json_vector(m.effort_()) << "}";
  return s.str();
}

std::string to_json(const geometry_msgs::msg::dds_::PoseStamped_& m) {
  const auto& p = m.pose_field_().position_();
  const auto& q = m.pose_field_().orientation_();
  const double position[3] = {p.x_(), p.y_(), p.z_()}, orientation[4] = {q.x_(), q.y_(), q.z_(), q.w_()};
  std::ostringstream s;
  s << "{\"stamp_ns\":" << stamp_ns(m.header_()) << ",\"frame_id\":\"" << m.header_().frame_id_()
    << "\",\"position\":" << json_array(position, 3) << ",\"orientation\":" << json_array(orientation, 4) << "}";
  return s.str();
}

std::string to_json(const geometry_msgs::msg::dds_::WrenchStamped_& m) {
  const auto& f = m.wrench_field_().force_();
  const auto& t = m.wrench_field_().torque_();
  const double force[3] = {f.x_(), f.y_(), f.z_()}, torque[3] = {t.x_(), t.y_(), t.z_()};
  std::ostringstream s;
  s << "{\"stamp_ns\":" << stamp_ns(m.header_()) << ",\"frame_id\":\"" << m.header_().frame_id_()
    << "\",\"force\":" << json_array(force, 3) << ",\"torque\":" << json_array(torque, 3) << "}";
  return s.str();
}

bool print_all = false;
bool reliable = false;

/// What the reader saw, from Fast DDS's listener thread.
template <class T>
struct Seen : DataReaderListener {
  std::mutex mutex;
  int samples = 0, matched = 0;
  int lost = 0, lost_after_first = 0;  // DDS's SAMPLE_LOST: reported gone by the writer, never received
  std::string first = "null";
  std::vector<int> incompatible;
  void on_data_available(DataReader* reader) override {
    T sample;
    SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard lock(mutex);
      if (samples++ == 0) first = to_json(sample);
      if (print_all) std::printf("{\"sample\":%s}\n", to_json(sample).c_str());
    }
  }
  void on_sample_lost(DataReader*, const SampleLostStatus& s) override {
    std::lock_guard lock(mutex);
    lost += s.total_count_change;
    if (samples > 0) lost_after_first += s.total_count_change;  // before it: what the match came too late for
  }
  void on_subscription_matched(DataReader*, const SubscriptionMatchedStatus& s) override {
    std::lock_guard lock(mutex);
    matched = std::max(matched, s.current_count);
  }
  void on_requested_incompatible_qos(DataReader*, const RequestedIncompatibleQosStatus& s) override {
    std::lock_guard lock(mutex);
    incompatible.push_back(static_cast<int>(s.last_policy_id));
  }
};

DomainParticipantQos loopback_qos(int domain) {
  DomainParticipantQos q;
  q.transport().use_builtin_transports = false;  // no shared memory: Cyclone speaks UDP
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  q.transport().user_transports.push_back(udp);
  for (int index = 0; index <= 30; ++index) {  // RTPS 9.6.1.1: PB + DG * domain + d1 + PG * index
    eprosima::fastrtps::rtps::Locator_t peer;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
    peer.port = static_cast<uint32_t>(7400 + 250 * domain + 10 + 2 * index);
    q.wire_protocol().builtin.initialPeersList.push_back(peer);
  }
  return q;
}

template <class PubSubType>
int read_topic(int domain, const std::string& partition, const std::string& topic_name, double seconds) {
  using T = typename PubSubType::type;
  auto* factory = DomainParticipantFactory::get_instance();
  DomainParticipant* participant = factory->create_participant(domain, loopback_qos(domain));
  if (participant == nullptr) return std::fprintf(stderr, "fastdds_peer: no participant\n"), 1;
  TypeSupport type(new PubSubType());
  type.register_type(participant);
  SubscriberQos sub_qos;
  if (!partition.empty()) sub_qos.partition().push_back(partition.c_str());  // none: the default partition, as ROS 2
  Subscriber* subscriber = participant->create_subscriber(sub_qos);
  Topic* topic = participant->create_topic(topic_name, type.get_type_name(), TOPIC_QOS_DEFAULT);
  DataReaderQos reader_qos;
  reader_qos.reliability().kind = reliable ? RELIABLE_RELIABILITY_QOS : BEST_EFFORT_RELIABILITY_QOS;
  if (reliable) reader_qos.history().kind = KEEP_ALL_HISTORY_QOS;
  Seen<T> seen;
  DataReader* reader = subscriber->create_datareader(topic, reader_qos, &seen);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!stop_requested && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  subscriber->delete_datareader(reader);
  {
    std::lock_guard lock(seen.mutex);
    std::string incompatible;
    for (int p : seen.incompatible) incompatible += (incompatible.empty() ? "" : ",") + std::to_string(p);
    std::printf(
        "{\"topic\":\"%s\",\"type\":\"%s\",\"matched\":%d,\"samples\":%d,\"lost\":%d,\"lost_after_first\":%d,"
        "\"first\":%s,\"incompatible\":[%s]}\n",
        topic_name.c_str(), type.get_type_name().c_str(), seen.matched, seen.samples, seen.lost, seen.lost_after_first,
        seen.first.c_str(), incompatible.c_str());
  }
  participant->delete_subscriber(subscriber);
  participant->delete_topic(topic);
  factory->delete_participant(participant);
  return 0;
}

/// Writes `seconds` of sensor_msgs/JointState commands with `effort` on `topic` at `rate_hz`.
int write_commands(int domain, const std::string& partition, const std::string& topic_name, const std::vector<double>& effort,
                   double rate_hz, double seconds, long nan_every) {
  auto* factory = DomainParticipantFactory::get_instance();
  DomainParticipant* participant = factory->create_participant(domain, loopback_qos(domain));
  if (participant == nullptr) return std::fprintf(stderr, "fastdds_peer: no participant\n"), 1;
  TypeSupport type(new sensor_msgs::msg::dds_::JointState_PubSubType());
  type.register_type(participant);
  PublisherQos pub_qos;
  if (!partition.empty()) pub_qos.partition().push_back(partition.c_str());
  Publisher* publisher = participant->create_publisher(pub_qos);
  Topic* topic = participant->create_topic(topic_name, type.get_type_name(), TOPIC_QOS_DEFAULT);
  DataWriterQos writer_qos;  // ROS 2's default: reliable, keep last
  writer_qos.reliability().kind = RELIABLE_RELIABILITY_QOS;
  DataWriter* writer = publisher->create_datawriter(topic, writer_qos);
  sensor_msgs::msg::dds_::JointState_ sample;
  for (std::size_t i = 0; i < effort.size(); ++i) sample.name_().push_back("joint" + std::to_string(i));
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  auto next = std::chrono::steady_clock::now();
  long written = 0;
  int matched = 0;
  while (!stop_requested && std::chrono::steady_clock::now() < end) {
    const auto now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
    sample.header_().stamp_().sec_(static_cast<int32_t>(now_ns / 1'000'000'000));
    sample.header_().stamp_().nanosec_(static_cast<uint32_t>(now_ns % 1'000'000'000));
    sample.effort_() = effort;
    if (nan_every > 0 && written % nan_every == nan_every - 1) sample.effort_()[effort.size() > 1 ? 1 : 0] = std::numeric_limits<double>::quiet_NaN();
    writer->write(&sample);
    ++written;
    PublicationMatchedStatus status;
    writer->get_publication_matched_status(status);
    matched = std::max(matched, status.current_count);
    next += period;
    std::this_thread::sleep_until(next);
  }
  std::printf("{\"topic\":\"%s\",\"written\":%ld,\"matched\":%d}\n", topic_name.c_str(), written, matched);
  publisher->delete_datawriter(writer);
  participant->delete_publisher(publisher);
  participant->delete_topic(topic);
  factory->delete_participant(participant);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int domain = -1;
  double seconds = 5;
  std::string partition, topic, type, write_topic;
  std::vector<double> effort;
  double rate_hz = 1000;
  long nan_every = 0;
  for (int i = 1; i < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--all" || key == "--reliable") {
      (key == "--all" ? print_all : reliable) = true;
      --i;
      continue;
    }
    if (i + 1 >= argc) return std::fprintf(stderr, "fastdds_peer: %s needs a value\n", key.c_str()), 2;
    const std::string value = argv[i + 1];
    if (key == "--domain") domain = std::stoi(value);
    else if (key == "--partition") partition = value;
    else if (key == "--read") topic = value;
    else if (key == "--write") write_topic = value;
    else if (key == "--rate") rate_hz = std::stod(value);
    else if (key == "--nan-every") nan_every = std::stol(value);
    else if (key == "--effort") {
      std::stringstream list(value);
      for (std::string item; std::getline(list, item, ',');) effort.push_back(std::stod(item));
    }
    else if (key == "--type") type = value;
    else if (key == "--seconds") seconds = std::stod(value);
    else return std::fprintf(stderr, "fastdds_peer: unknown option %s\n", key.c_str()), 2;
  }
  if (domain >= 0 && !write_topic.empty() && type == "ros2_JointState" && !effort.empty()) {
    std::setvbuf(stdout, nullptr, _IOLBF, 0);
    for (int sig : {SIGINT, SIGTERM}) std::signal(sig, [](int) { stop_requested = true; });
    return write_commands(domain, partition, write_topic, effort, rate_hz, seconds, nan_every);
  }
  if (domain < 0 || topic.empty() || type.empty())
    return std::fprintf(stderr, "usage: fastdds_peer --domain D [--partition P] --read TOPIC --type TYPE [--seconds S] [--all] [--reliable]\n"), 2;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  for (int sig : {SIGINT, SIGTERM}) std::signal(sig, [](int) { stop_requested = true; });
  if (type == "JointState") return read_topic<teleop::msg::JointStatePubSubType>(domain, partition, topic, seconds);
  if (type == "TaskState") return read_topic<teleop::msg::TaskStatePubSubType>(domain, partition, topic, seconds);
  if (type == "ros2_JointState")
    return read_topic<sensor_msgs::msg::dds_::JointState_PubSubType>(domain, partition, topic, seconds);
  if (type == "ros2_PoseStamped")
    return read_topic<geometry_msgs::msg::dds_::PoseStamped_PubSubType>(domain, partition, topic, seconds);
  if (type == "ros2_WrenchStamped")
    return read_topic<geometry_msgs::msg::dds_::WrenchStamped_PubSubType>(domain, partition, topic, seconds);
  return std::fprintf(stderr, "fastdds_peer: unknown --type %s\n", type.c_str()), 2;
}
