#include "runtime/stale_watch.hpp"

#include <gtest/gtest.h>

namespace teleop::runtime {
namespace {

TEST(StaleWatch, NotFreshNorStaleBeforeTheFirstSample) {
  StaleWatch w(0.02);
  EXPECT_FALSE(w.update(5.0));
  EXPECT_FALSE(w.stale());
  EXPECT_FALSE(w.ever_received());
  EXPECT_EQ(w.episodes(), 0);
  EXPECT_FALSE(w.take_change().has_value());
}

TEST(StaleWatch, StaleBeyondTheMaxAgeFreshOnTheNextSampleAndEachEpisodeCounted) {
  StaleWatch w(0.02);
  w.accepted(1.0);
  EXPECT_TRUE(w.fresh());
  EXPECT_EQ(w.take_change(), std::optional<bool>(true));
  EXPECT_TRUE(w.update(1.02)) << "an age equal to the max age is still fresh";
  EXPECT_FALSE(w.update(1.021));
  EXPECT_TRUE(w.stale());
  EXPECT_EQ(w.take_change(), std::optional<bool>(false));
  EXPECT_FALSE(w.take_change().has_value()) << "a change is reported once";
  EXPECT_FALSE(w.update(2.0));
  w.accepted(2.5);
  EXPECT_TRUE(w.fresh());
  EXPECT_EQ(w.take_change(), std::optional<bool>(true));
  EXPECT_EQ(w.episodes(), 1);
  EXPECT_DOUBLE_EQ(w.kept()[0].from_s, 1.02);
  EXPECT_DOUBLE_EQ(w.kept()[0].to_s, 2.5);
  EXPECT_NEAR(w.stale_s(), 1.48, 1e-12);
  // A second, shorter episode, still open at the end.
  EXPECT_FALSE(w.update(2.6));
  EXPECT_EQ(w.episodes(), 2);
  EXPECT_LT(w.kept()[1].to_s, 0) << "still stale";
  EXPECT_NEAR(w.longest_s(), 1.48, 1e-12);
}

TEST(StaleWatch, KeepsTheFirstEpisodesAndCountsTheRest) {
  StaleWatch w(0.01);
  double t = 0;
  for (std::size_t i = 0; i < StaleWatch::kKeptEpisodes + 5; ++i) {
    w.accepted(t);
    t += 0.05;
    w.update(t);
    t += 0.05;
  }
  w.accepted(t);
  EXPECT_EQ(w.episodes(), static_cast<int64_t>(StaleWatch::kKeptEpisodes + 5));
  EXPECT_NEAR(w.kept().back().to_s - w.kept().back().from_s, 0.09, 1e-9);
}

}  // namespace
}  // namespace teleop::runtime
