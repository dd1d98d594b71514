#pragma once
/// The agent protocol over DDS: one participant in the partition "teleop.agents" of the run's
/// domain, a writer on one topic and a reader on the other (the launcher writes agent/command and
/// reads agent/event, an agent the reverse). Packets for another host are filtered by the caller.
#include <cstdint>
#include <memory>

#include "agent_packet.hpp"

namespace teleop::agent {

enum class Side { launcher, agent };

/// Throws dds::DdsError if the participant or an endpoint cannot be created.
std::unique_ptr<Transport> make_dds_transport(uint32_t domain, Side side);

}  // namespace teleop::agent
