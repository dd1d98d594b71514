// The service lifecycle state machine with a fake node (no DDS): the order of the transitions, what
// each tick's status does, and a whole active phase on a real PeriodicLoop.
#include "runtime/lifecycle.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/clock.hpp"
#include "runtime/signals.hpp"

using namespace teleop::runtime;

namespace {

/// Records every call; tick i returns script[i] (ok past the end of the script).
class FakeNode final : public ServiceNode {
 public:
  FakeNode(std::vector<std::string>& calls, std::vector<TickStatus> script) : calls_(calls), script_(std::move(script)) {}
  void require_matches(teleop::dds::MatchWaiter&) override { calls_.push_back("require_matches"); }
  void activate(const RunWindow& run) override {
    calls_.push_back("activate");
    activated_with = run;
  }
  TickStatus tick(const Tick& t) override {
    ticked.push_back(t.index);
    if (on_tick) on_tick(t);
    const auto i = ticked.size() - 1;
    return i < script_.size() ? script_[i] : TickStatus::ok;
  }
  void deactivate() override { calls_.push_back("deactivate"); }
  nlohmann::json finish() override {
    calls_.push_back("finish");
    return {{"received", nlohmann::json::object()}, {"node_counter", 7}};
  }

  RunWindow activated_with;
  std::vector<int64_t> ticked;
  std::function<void(const Tick&)> on_tick;

 private:
  std::vector<std::string>& calls_;
  std::vector<TickStatus> script_;
};

Tick tick_at(int64_t index) { return Tick{index, index == 0 ? 0 : 1, 0, static_cast<double>(index) * 1e-3, 0}; }

class LifecycleTest : public ::testing::Test {
 protected:
  FakeNode& configure(std::vector<TickStatus> script = {}) {
    auto& node = lc_.configure([&] { return std::make_unique<FakeNode>(calls_, std::move(script)); });
    return static_cast<FakeNode&>(node);
  }
  std::vector<std::string> calls_;
  Lifecycle lc_;
};

}  // namespace

TEST_F(LifecycleTest, GoesThroughTheStatesInOrder) {
  EXPECT_EQ(lc_.state(), LifecycleState::unconfigured);
  FakeNode& node = configure();
  EXPECT_EQ(lc_.state(), LifecycleState::inactive);
  EXPECT_EQ(&lc_.node(), &node);
  lc_.activate({123, 2.5});
  EXPECT_EQ(lc_.state(), LifecycleState::active);
  EXPECT_EQ(node.activated_with.start_time_ns, 123);
  EXPECT_EQ(node.activated_with.duration_s, 2.5);
  EXPECT_TRUE(lc_.tick(tick_at(0)));
  EXPECT_TRUE(lc_.tick(tick_at(1)));
  lc_.deactivate();
  EXPECT_EQ(lc_.state(), LifecycleState::inactive);
  const auto report = lc_.finish();
  EXPECT_EQ(lc_.state(), LifecycleState::finished);
  EXPECT_EQ(calls_, (std::vector<std::string>{"activate", "deactivate", "finish"}));
  EXPECT_EQ(node.ticked, (std::vector<int64_t>{0, 1}));
  // The node's own counters stay, the lifecycle adds its tick counts.
  EXPECT_EQ(report.at("node_counter"), 7);
  EXPECT_EQ(report.at("ticks_by_status").at("ok"), 2);
  EXPECT_EQ(report.at("ticks_by_status").at("error"), 0);
  EXPECT_EQ(report.at("ticks_by_status").at("deactivate"), 0);
  EXPECT_FALSE(report.contains("first_error_tick"));
  EXPECT_EQ(report.at("ended_by_node"), false);
}

TEST_F(LifecycleTest, RefusesTransitionsOutOfOrder) {
  EXPECT_THROW(lc_.activate({}), std::logic_error);
  EXPECT_THROW(lc_.finish(), std::logic_error);
  EXPECT_THROW(lc_.node(), std::logic_error);
  FakeNode& node = configure();
  EXPECT_THROW(configure(), std::logic_error);
  EXPECT_THROW(lc_.deactivate(), std::logic_error);
  // A tick outside the active state does not reach the node (and does not throw: it is the loop's path).
  EXPECT_FALSE(lc_.tick(tick_at(0)));
  EXPECT_TRUE(node.ticked.empty());
  lc_.activate({});
  EXPECT_THROW(lc_.activate({}), std::logic_error);
  EXPECT_THROW(lc_.finish(), std::logic_error);
  lc_.deactivate();
  lc_.finish();
  EXPECT_THROW(lc_.finish(), std::logic_error);
  EXPECT_FALSE(lc_.tick(tick_at(1)));
  EXPECT_TRUE(node.ticked.empty());
}

TEST_F(LifecycleTest, AFailingConfigureLeavesItUnconfigured) {
  EXPECT_THROW(lc_.configure([]() -> std::unique_ptr<ServiceNode> { throw std::invalid_argument("bad gain"); }),
               std::invalid_argument);
  EXPECT_EQ(lc_.state(), LifecycleState::unconfigured);
  EXPECT_THROW(lc_.configure([] { return std::unique_ptr<ServiceNode>(); }), std::logic_error);
  EXPECT_EQ(lc_.state(), LifecycleState::unconfigured);
  configure();  // a later configure may still succeed
  EXPECT_EQ(lc_.state(), LifecycleState::inactive);
}

TEST_F(LifecycleTest, FinishWithoutARunIsAllowed) {
  // Stopped before the launcher's START: the node is finished (its log closed) without activation.
  configure();
  const auto report = lc_.finish();
  EXPECT_EQ(calls_, (std::vector<std::string>{"finish"}));
  EXPECT_EQ(report.at("ticks_by_status").at("ok"), 0);
}

TEST_F(LifecycleTest, ErrorTicksAreCountedAndTheRunGoesOn) {
  using S = TickStatus;
  FakeNode& node = configure({S::ok, S::error, S::ok, S::error, S::error});
  lc_.activate({});
  for (int64_t i = 0; i < 6; ++i) EXPECT_TRUE(lc_.tick(tick_at(i))) << i;
  EXPECT_EQ(node.ticked.size(), 6u);
  EXPECT_EQ(lc_.ok_ticks(), 3);
  EXPECT_EQ(lc_.error_ticks(), 3);
  EXPECT_EQ(lc_.first_error_tick(), 1);
  lc_.deactivate();
  const auto report = lc_.finish();
  EXPECT_EQ(report.at("ticks_by_status").at("error"), 3);
  EXPECT_EQ(report.at("first_error_tick"), 1);
  EXPECT_EQ(report.at("ended_by_node"), false);
}

TEST_F(LifecycleTest, ADeactivateTickEndsTheRunAndNoFurtherTickReachesTheNode) {
  using S = TickStatus;
  FakeNode& node = configure({S::ok, S::ok, S::deactivate});
  lc_.activate({});
  EXPECT_TRUE(lc_.tick(tick_at(0)));
  EXPECT_TRUE(lc_.tick(tick_at(1)));
  EXPECT_FALSE(lc_.tick(tick_at(2)));
  EXPECT_FALSE(lc_.tick(tick_at(3)));
  EXPECT_EQ(node.ticked, (std::vector<int64_t>{0, 1, 2}));
  EXPECT_TRUE(lc_.ended_by_node());
  lc_.deactivate();
  const auto report = lc_.finish();
  EXPECT_EQ(report.at("ended_by_node"), true);
  EXPECT_EQ(report.at("ticks_by_status").at("deactivate"), 1);
  EXPECT_EQ(report.at("ticks_by_status").at("ok"), 2);
}

TEST_F(LifecycleTest, RunOnALoopEndsAtTheNodesDeactivate) {
  std::vector<TickStatus> script(5, TickStatus::ok);
  script.push_back(TickStatus::deactivate);
  FakeNode& node = configure(script);
  PeriodicLoop loop(1000.0);
  std::atomic<bool> stop{false};
  // A 10 s run that the node ends at its sixth tick.
  const int64_t ran = lc_.run(loop, {wall_time_ns(), 10.0}, stop);
  EXPECT_EQ(ran, 6);
  EXPECT_EQ(node.ticked.size(), 6u);
  EXPECT_EQ(lc_.state(), LifecycleState::inactive);
  EXPECT_EQ(calls_, (std::vector<std::string>{"activate", "deactivate"}));
  EXPECT_TRUE(lc_.ended_by_node());
}

TEST_F(LifecycleTest, RunOnALoopEndsWhenStopIsSet) {
  FakeNode& node = configure();
  std::atomic<bool> stop{false};
  // At the fourth tick (counted, not by index: a loaded host may skip deadlines), as the signal
  // handler or RUN_STOP would.
  node.on_tick = [&](const Tick&) {
    if (node.ticked.size() == 4) stop.store(true);
  };
  PeriodicLoop loop(1000.0);
  const int64_t ran = lc_.run(loop, {wall_time_ns(), 10.0}, stop);
  EXPECT_EQ(ran, 4);
  EXPECT_FALSE(lc_.ended_by_node());
  EXPECT_EQ(calls_, (std::vector<std::string>{"activate", "deactivate"}));
}

TEST_F(LifecycleTest, RunWithStopAlreadySetTicksNothing) {
  FakeNode& node = configure();
  std::atomic<bool> stop{true};
  PeriodicLoop loop(1000.0);
  EXPECT_EQ(lc_.run(loop, {wall_time_ns(), 1.0}, stop), 0);
  EXPECT_TRUE(node.ticked.empty());
  EXPECT_EQ(lc_.state(), LifecycleState::inactive);
}

TEST(StopSignals, SigtermSetsTheStopFlag) {
  install_stop_signal_handlers();
  clear_stop();
  EXPECT_FALSE(stop_requested());
  ASSERT_EQ(::raise(SIGTERM), 0);  // handled: the test process goes on
  EXPECT_TRUE(stop_requested());
  clear_stop();
  ASSERT_EQ(::raise(SIGINT), 0);
  EXPECT_TRUE(stop_requested());
  clear_stop();
}
