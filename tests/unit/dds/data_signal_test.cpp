// detail::DataSignal, the futex word Reader::wait_for_data() and DataWaiter wake through: a raise
// before the wait is kept, a wait consumes it, a timeout leaves nothing behind, and a raise from
// another thread wakes a waiter with or without a deadline. No DDS here.
#include "dds/detail/data_signal.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace teleop::dds::detail {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

TEST(DataSignal, ARaiseBeforeTheWaitIsKeptAndConsumedOnce) {
  DataSignal s;
  s.raise();
  s.raise();  // two raises before a wait are one wake-up
  EXPECT_TRUE(s.wait_until(Clock::now()));
  EXPECT_FALSE(s.wait_until(Clock::now() + 10ms)) << "the raise was consumed by the first wait";
}

TEST(DataSignal, ATimedOutWaitLeavesTheSignalLoweredAndTheNextRaiseWorks) {
  DataSignal s;
  EXPECT_FALSE(s.wait_until(Clock::now() - 1s));  // a deadline in the past
  EXPECT_FALSE(s.wait_until(Clock::now() + 5ms));
  s.raise();
  EXPECT_TRUE(s.wait_until(Clock::now() + 5s));
}

TEST(DataSignal, ARaiseFromAnotherThreadWakesAWaiterWithAndWithoutADeadline) {
  for (const bool forever : {false, true}) {
    DataSignal s;
    std::atomic<bool> woke{false};
    std::thread waiter([&] {
      woke = s.wait_until(forever ? Clock::time_point::max() : Clock::now() + 30s);
    });
    std::this_thread::sleep_for(20ms);  // most likely asleep in the futex by now; either way it must wake
    s.raise();
    waiter.join();
    EXPECT_TRUE(woke.load()) << (forever ? "no deadline" : "30 s deadline");
  }
}

TEST(DataSignal, EveryBatchOfRaisesWakesTheWaiterAndNoneIsLostAtTheEnd) {
  // A producer raises 20000 times while the waiter consumes; the waiter then sees the producer's last
  // raise (after `done`) however the two interleaved, and never sleeps past it.
  DataSignal s;
  std::atomic<bool> done{false};
  int wakes = 0;
  std::thread producer([&] {
    for (int i = 0; i < 20000; ++i) s.raise();
    done = true;
    s.raise();
  });
  while (true) {
    ASSERT_TRUE(s.wait_until(Clock::now() + 30s)) << "a raise was lost: the waiter slept to its deadline";
    ++wakes;
    if (done.load()) break;
  }
  producer.join();
  EXPECT_GE(wakes, 1);
  EXPECT_LE(wakes, 20001);
}

}  // namespace
}  // namespace teleop::dds::detail
