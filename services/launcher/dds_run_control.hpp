#pragma once
/// RunControlPublisher over DDS (the only launcher file that uses the DDS layer).
#include <cstdint>
#include <memory>
#include <string>

#include "run_control.hpp"

namespace teleop::launcher {

/// Creates a participant in (`domain`, `partition`) and a RunControl writer with the
/// "run_control" QoS profile. Throws dds::DdsError on failure. Call after CYCLONEDDS_URI is set.
std::unique_ptr<RunControlPublisher> make_dds_run_control(std::uint32_t domain, const std::string& partition);

}  // namespace teleop::launcher
