#pragma once
/// The design code's one way to refuse its arguments.
#include <stdexcept>
#include <string>

namespace teleop::control::detail {

/// Throws std::invalid_argument(what): the design functions' documented error.
[[noreturn]] inline void fail(const std::string& what) { throw std::invalid_argument(what); }

}  // namespace teleop::control::detail
