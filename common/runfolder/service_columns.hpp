#pragma once
/// The CSV columns of one service of a scenario, from the run folder's schema (schema.hpp): which
/// layout its kind and settings write, for how many joints, with which law's or links' columns.
/// The nodes open their logs with these, and the launcher sizes a run's files from them
/// (disk_budget.hpp). DDS-free.
#include <vector>

#include "config/scenario.hpp"
#include "runfolder/schema.hpp"

namespace teleop::runfolder {

/// The schema's layout name of `service`: "station", "joint_station" (reference.space: joint),
/// "operator_station", "plant", "contact_plant", "chain_plant" (a plant whose device is driven by
/// joint rates through a virtual chain), "controller", "bilateral_controller" (with a channel) or
/// "delay_estimator".
const char* layout_kind(const config::Scenario& scenario, const config::ServiceConfig& service);

/// The columns of `service`'s `<name>.csv`, in the order its node writes them: its layout for its
/// robot's joints (the size of the robot's initial_q), then its law's columns (a controller) or one
/// group per probed link (a delay estimator).
std::vector<Column> service_columns(const config::Scenario& scenario, const config::ServiceConfig& service);

}  // namespace teleop::runfolder
