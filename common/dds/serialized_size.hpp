#pragma once
/// How many bytes a sample takes on the wire, as Cyclone serialises it.
#include <cstddef>

#include "dds/participant.hpp"
#include "dds/topic_traits.hpp"

namespace teleop::dds {

namespace detail {
/// Untyped serialized_size (src/serialized_size.cpp).
std::size_t serialized_size(const Participant& participant, const dds_topic_descriptor_t* descriptor,
                            const void* sample);
}  // namespace detail

/// Bytes of `sample`'s serialised form (XCDR2 for the project's @appendable types: its DHEADER and
/// members), without the 4-byte encapsulation header in front of every RTPS payload. This is what
/// ddsperf's "size S" counts for its KS topic, so a ddsperf run with this size moves as many bytes
/// per sample as a T. Variable-length members (strings) make it depend on the sample's content.
/// Writes the sample once through a private topic of `participant` (a local writer and reader,
/// nothing leaves the process) and reads the serialised form back. Throws DdsError on failure.
template <MessageType T>
std::size_t serialized_size(const Participant& participant, const T& sample) {
  return detail::serialized_size(participant, TopicTraits<T>::descriptor(), &sample);
}

}  // namespace teleop::dds
