#pragma once
// The message of the std::invalid_argument a call throws, for tests of refusal messages.
#include <stdexcept>
#include <string>

namespace teleop::test {

/// what() of the std::invalid_argument that f() throws; "" if it throws none.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace teleop::test
