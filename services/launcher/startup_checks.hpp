#pragma once
/// What every service of a scenario checks at start-up before it creates a DDS entity (its model,
/// its law's design, its core's settings, a joint station's CSV), run in the launcher: by
/// `teleop_launch --check` and before a run spawns anything, so whatever passes --check starts and a
/// run never starts services that one of them will then refuse.
#include <optional>
#include <string>

#include "config/scenario.hpp"

namespace teleop::launcher {

/// Builds each service's DDS-free start-up parts (controller_setup.hpp, plant_setup.hpp,
/// station_setup.hpp, estimator_setup.hpp) and returns the first failure, naming the service
/// ("<file>: services.<name>: <what>"), or nothing.
std::optional<std::string> check_service_startup(const config::Scenario& scenario);

}  // namespace teleop::launcher
