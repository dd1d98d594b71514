#pragma once
// DDS isolation for unit tests: a per-process domain and a per-test partition, so tests running
// side by side never see each other's samples.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <string>

namespace teleop::test {

inline uint32_t test_domain() { return static_cast<uint32_t>(::getpid() % 200 + 10); }

inline std::string unique_partition() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return std::string("test-") + std::to_string(::getpid()) + "-" + info->test_suite_name() + "." + info->name();
}

}  // namespace teleop::test
