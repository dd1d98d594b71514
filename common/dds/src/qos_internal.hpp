#pragma once
// Private to teleop_dds: conversion of a QosProfile to a Cyclone dds_qos_t.
#include <dds/dds.h>

#include <memory>
#include <optional>
#include <string>

#include "dds/qos_profiles.hpp"

namespace teleop::dds::detail {

struct QosDeleter {
  void operator()(dds_qos_t* qos) const noexcept { dds_delete_qos(qos); }
};
/// Owning dds_qos_t pointer.
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

/// A fresh, empty dds_qos_t (throws DdsError if allocation fails).
QosPtr make_empty_qos();

/// dds_qos_t carrying every policy of the profile: reliability with max blocking time, history kind
/// and depth, durability, deadline, liveliness kind and lease, latency budget. Throws
/// std::invalid_argument naming the profile, the field and the value for a depth < 1 (keep_last)
/// or a negative or NaN duration.
QosPtr make_qos(const QosProfile& profile);

/// What an incompatible-QoS status's last_policy_id refused, in words: "reliability", ..., "message
/// type (a build with another idl/teleop.idl?)", "data representation (...)". Used where our own
/// endpoints wait for their matches (MatchWaiter) and where any refused match is logged (Participant).
std::string incompatible_policy(dds_qos_policy_id_t policy);

/// Seconds to dds_duration_t nanoseconds, rounded to the nearest; +infinity (or beyond the
/// dds_duration_t range) is DDS_INFINITY.
dds_duration_t to_duration(double seconds);
/// As to_duration(double); empty is DDS_INFINITY.
dds_duration_t to_duration(const std::optional<double>& seconds);

}  // namespace teleop::dds::detail
