#pragma once
// Private to teleop_dds: conversion of a QosProfile to a Cyclone dds_qos_t.
#include <dds/dds.h>

#include <memory>

#include "dds/qos_profiles.hpp"

namespace teleop::dds::detail {

struct QosDeleter {
  void operator()(dds_qos_t* qos) const noexcept { dds_delete_qos(qos); }
};
/// Owning dds_qos_t pointer.
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

/// A fresh, empty dds_qos_t (throws DdsError if allocation fails).
QosPtr make_empty_qos();

/// dds_qos_t carrying every policy of the profile (reliability, history, durability, deadline).
QosPtr make_qos(const QosProfile& profile);

/// Seconds to dds_duration_t nanoseconds.
dds_duration_t to_duration(double seconds);

}  // namespace teleop::dds::detail
