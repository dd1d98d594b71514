#include "station/recorded_master.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "dds/topic_traits.hpp"
#include "dds/topic_types.hpp"
#include "recording/mcap_reader.hpp"

namespace teleop::station {

namespace {

/// What the checks every received sample passes (runtime/messages.hpp) say of a recorded one, in words.
std::string problem_of(runtime::Rejection r, int joint_count, int dof) {
  switch (r) {
    case runtime::Rejection::none: return "";
    case runtime::Rejection::joint_count:
      return "has " + std::to_string(joint_count) + " joints, the master " + std::to_string(dof);
    case runtime::Rejection::non_finite: return "holds a non-finite value";
    case runtime::Rejection::out_of_range: return "holds a value outside the master's joint box or plausible range";
    case runtime::Rejection::wrong_robot: return "is of another robot than the station's";
    default: return std::string("is refused: ") + runtime::to_string(r);
  }
}
std::string problem_of(const teleop_msg_JointState& s, const MasterChecks& c) {
  return problem_of(runtime::check_joint_state(s, c.robot_id, c.dof, c.bounds), s.joint_count, c.dof);
}
std::string problem_of(const teleop_msg_TaskState& s, const MasterChecks& c) {
  if (!runtime::same_robot(s.robot_id, c.robot_id)) return problem_of(runtime::Rejection::wrong_robot, 0, c.dof);
  return problem_of(runtime::check_task_state(s), 0, c.dof);
}

/// One of the station's topics, as it is read from the file.
struct Track {
  std::string topic;
  const dds::TopicType* type;
  int channel = -1;             // its one channel (-1: none seen)
  std::vector<std::string> writers;
  std::function<void(const recording::McapMessageView&)> take;
};

template <class T>
Track track(const std::string& topic, std::vector<Recorded<T>>& out, const std::filesystem::path& file,
            const MasterChecks& checks) {
  const auto* type = dds::find_topic_type(dds::TopicTraits<T>::type_name);
  Track t{topic, type, -1, {}, {}};
  t.take = [&out, type, topic, file, &checks](const recording::McapMessageView& m) {
    Recorded<T> r;
    r.published_ns = static_cast<int64_t>(m.publish_time);
    const auto where = [&] {
      return file.string() + ": topic " + topic + ", recorded sample " + std::to_string(m.sequence) + " ";
    };
    if (auto why = dds::decode_serialized(*type, m.data, &r.sample)) throw std::runtime_error(where() + "does not decode: " + *why);
    if (const auto why = problem_of(r.sample, checks); !why.empty()) throw std::runtime_error(where() + why);
    out.push_back(r);
  };
  return t;
}

template <class T>
void sort_by_publication(std::vector<Recorded<T>>& v) {
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.published_ns < b.published_ns; });
}

}  // namespace

RecordedMasterTracks load_recorded_master(const std::filesystem::path& file, const config::StationConfig& st,
                                          const MasterChecks& checks) {
  RecordedMasterTracks tracks;
  tracks.file = file;
  std::vector<Track> wanted;
  wanted.push_back(track(st.measured_js_topic, tracks.measured_js, file, checks));
  wanted.push_back(track(st.measured_cp_topic, tracks.measured_cp, file, checks));
  wanted.push_back(track(st.setpoint_cp_topic, tracks.setpoint_cp, file, checks));
  std::map<int, Track*> by_channel;
  std::vector<std::string> topics_held;
  const auto on_channel = [&](const recording::McapChannelInfo& c) {
    topics_held.push_back(c.topic);
    for (auto& t : wanted) {
      if (c.topic != t.topic) continue;
      if (c.schema_name != t.type->name)
        throw std::runtime_error(file.string() + ": topic " + c.topic + " holds " + c.schema_name + ", not " +
                                 std::string(t.type->name));
      const auto guid = c.metadata.contains("writer_guid") ? c.metadata.at("writer_guid") : "channel " + std::to_string(c.id);
      t.writers.push_back(guid);
      if (t.writers.size() > 1) {
        std::string list;
        for (const auto& w : t.writers) list += (list.empty() ? "" : ", ") + w;
        throw std::runtime_error(file.string() + ": topic " + c.topic + " was written by more than one writer (" +
                                 list + "): which one is the master is not known");
      }
      by_channel[c.id] = &t;
    }
  };
  const auto on_message = [&](const recording::McapChannelInfo& c, const recording::McapMessageView& m) {
    if (auto it = by_channel.find(c.id); it != by_channel.end()) it->second->take(m);
  };
  recording::read_mcap(file, on_channel, on_message);  // throws naming the file for what is no MCAP
  for (const auto& t : wanted) {
    if (!t.writers.empty()) continue;
    std::sort(topics_held.begin(), topics_held.end());
    topics_held.erase(std::unique(topics_held.begin(), topics_held.end()), topics_held.end());
    std::string list;
    for (const auto& h : topics_held) list += (list.empty() ? "" : ", ") + h;
    throw std::runtime_error(file.string() + ": holds no topic " + t.topic + " (it holds: " +
                             (list.empty() ? "nothing" : list) + ")");
  }
  if (tracks.measured_js.empty() || tracks.measured_cp.empty() || tracks.setpoint_cp.empty())
    throw std::runtime_error(file.string() + ": a topic of the station holds no sample");
  sort_by_publication(tracks.measured_js);
  sort_by_publication(tracks.measured_cp);
  sort_by_publication(tracks.setpoint_cp);
  return tracks;
}

RecordedMaster::RecordedMaster(RecordedMasterTracks tracks, int dof)
    : tracks_(std::move(tracks)), q_(JointVector::Zero(dof)), dq_(JointVector::Zero(dof)), tau_(JointVector::Zero(dof)) {
  if (tracks_.measured_js.empty() || tracks_.measured_cp.empty() || tracks_.setpoint_cp.empty())
    throw std::invalid_argument("RecordedMaster: a track is empty");
}

void RecordedMaster::advance(int64_t now_ns) {
  if (!started_) {
    const int64_t first = std::min({tracks_.measured_js.front().published_ns, tracks_.measured_cp.front().published_ns,
                                    tracks_.setpoint_cp.front().published_ns});
    offset_ns_ = now_ns - first;
    started_ = true;
  }
  const int64_t recorded_now = now_ns - offset_ns_;
  const auto due = [&](const auto& track, std::size_t& next) {
    const std::size_t before = next;
    while (next < track.size() && track[next].published_ns <= recorded_now) ++next;
    return next > before ? &track[next - 1].sample : nullptr;
  };
  const bool was_ended = ended();
  if (const auto* s = due(tracks_.measured_js, next_js_)) {
    const int n = static_cast<int>(q_.size());
    for (int i = 0; i < n; ++i) {
      q_(i) = s->position[i];
      dq_(i) = s->velocity[i];
      tau_(i) = s->effort[i];
    }
  }
  if (const auto* s = due(tracks_.measured_cp, next_cp_)) {
    tip_ = Vector3(s->position[0], s->position[1], s->position[2]);
    tip_velocity_ = Vector3(s->velocity[0], s->velocity[1], s->velocity[2]);
  }
  if (const auto* s = due(tracks_.setpoint_cp, next_setpoint_)) {
    reference_.position = Vector3(s->position[0], s->position[1], s->position[2]);
    reference_.velocity = Vector3(s->velocity[0], s->velocity[1], s->velocity[2]);
  }
  if (!was_ended && ended()) ended_at_ns_ = now_ns;
}

bool RecordedMaster::ended() const {
  return next_js_ == tracks_.measured_js.size() && next_cp_ == tracks_.measured_cp.size() &&
         next_setpoint_ == tracks_.setpoint_cp.size();
}

nlohmann::json RecordedMaster::report(const config::StationConfig& st) const {
  const int64_t first = std::min({tracks_.measured_js.front().published_ns, tracks_.measured_cp.front().published_ns,
                                  tracks_.setpoint_cp.front().published_ns});
  const int64_t last = std::max({tracks_.measured_js.back().published_ns, tracks_.measured_cp.back().published_ns,
                                 tracks_.setpoint_cp.back().published_ns});
  nlohmann::json j;
  j["file"] = tracks_.file.string();
  j["recorded_s"] = static_cast<double>(last - first) * 1e-9;
  j["offset_s"] = static_cast<double>(offset_ns_) * 1e-9;
  j["topics"][st.measured_js_topic] = {{"played", next_js_}, {"recorded", tracks_.measured_js.size()}};
  j["topics"][st.measured_cp_topic] = {{"played", next_cp_}, {"recorded", tracks_.measured_cp.size()}};
  j["topics"][st.setpoint_cp_topic] = {{"played", next_setpoint_}, {"recorded", tracks_.setpoint_cp.size()}};
  j["ended_at_ns"] = ended() ? nlohmann::json(ended_at_ns_) : nlohmann::json(nullptr);
  return j;
}

}  // namespace teleop::station
