// The progress line's ETA to a protocol's end (src/app/protocol_eta.cpp) on hand-made rows whose
// answers are worked out in the comments.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "wetcd/app/protocol_eta.hpp"

using namespace wetcd;

TEST(ProtocolEta, LinearRateGivesTheStepsLeft) {
  // axial_strain 0.010, 0.011, 0.012 at steps 100, 110, 120: 1e-4 a step; 0.03 is 0.018 away.
  const std::vector<ConditionSample> rows{{100, 0.010}, {110, 0.011}, {120, 0.012}};
  const auto left = steps_to_condition(rows, 0.03, true, false);
  ASSERT_TRUE(left);
  EXPECT_NEAR(*left, 180.0, 1e-9);
}

TEST(ProtocolEta, LeastSquaresRateOverScatteredRows) {
  // Steps 0, 10, 20, 30, values 0, 1.2, 1.8, 3.0: mean step 15, mean value 1.5,
  // sxy = 22.5 + 1.5 + 1.5 + 22.5 = 48, sxx = 500, slope 0.096; from the last value 3.0 to 6.0:
  // 3 / 0.096 = 31.25 steps.
  const std::vector<ConditionSample> rows{{0, 0.0}, {10, 1.2}, {20, 1.8}, {30, 3.0}};
  const auto left = steps_to_condition(rows, 6.0, true, false);
  ASSERT_TRUE(left);
  EXPECT_NEAR(*left, 31.25, 1e-12);
}

TEST(ProtocolEta, KineticEnergyDecaysExponentially) {
  // E = 100 exp(-0.01 step) at steps 0, 50, 100; the target 100 exp(-3) is reached at step 300.
  std::vector<ConditionSample> rows;
  for (double s : {0.0, 50.0, 100.0}) rows.push_back({s, 100 * std::exp(-0.01 * s)});
  const auto left = steps_to_condition(rows, 100 * std::exp(-3.0), false, true);
  ASSERT_TRUE(left);
  EXPECT_NEAR(*left, 200.0, 1e-9);
  // The same rows read linearly: slope (E(100) - E(0)) / 100 at evenly spaced rows is the
  // least-squares slope of three points, -0.632121 a step; from E(100) = 36.7879 to 4.97871 it
  // is (36.7879 - 4.97871) / 0.632121 = 50.32 steps (the linear reading underestimates a decay).
  const auto linear = steps_to_condition(rows, 100 * std::exp(-3.0), false, false);
  ASSERT_TRUE(linear);
  EXPECT_NEAR(*linear, (100 * std::exp(-1.0) - 100 * std::exp(-3.0)) / ((100 - 100 * std::exp(-1.0)) / 100), 1e-9);
}

TEST(ProtocolEta, FallingQuantityTowardsALowerTarget) {
  // A wall from 10 down to 5 at 1 a step, at 8 now: 3 steps.
  const std::vector<ConditionSample> rows{{0, 10}, {1, 9}, {2, 8}};
  const auto left = steps_to_condition(rows, 5, false, false);
  ASSERT_TRUE(left);
  EXPECT_NEAR(*left, 3.0, 1e-12);
}

TEST(ProtocolEta, ReachedIsZero) {
  const std::vector<ConditionSample> rising{{0, 0.59}, {10, 0.6001}};
  EXPECT_EQ(steps_to_condition(rising, 0.6, true, false), 0.0);
  const std::vector<ConditionSample> one{{10, 0.5}};
  EXPECT_EQ(steps_to_condition(one, 1.0, false, true), 0.0);  // 0.5 <= 1
}

TEST(ProtocolEta, NoEstimateWithoutARateTowardsTheTarget) {
  const std::vector<ConditionSample> away{{0, 0.58}, {10, 0.57}};  // compaction going backwards
  EXPECT_FALSE(steps_to_condition(away, 0.6, true, false));
  const std::vector<ConditionSample> flat{{0, 0.58}, {10, 0.58}, {20, 0.58}};
  EXPECT_FALSE(steps_to_condition(flat, 0.6, true, false));
  const std::vector<ConditionSample> one{{10, 0.58}};
  EXPECT_FALSE(steps_to_condition(one, 0.6, true, false));
  const std::vector<ConditionSample> same_step{{10, 0.57}, {10, 0.58}};
  EXPECT_FALSE(steps_to_condition(same_step, 0.6, true, false));
  EXPECT_FALSE(steps_to_condition({}, 0.6, true, false));
  const std::vector<ConditionSample> nan{{0, 0.57}, {10, std::nan("")}};
  EXPECT_FALSE(steps_to_condition(nan, 0.6, true, false));
  // log of a zero energy, or a target of zero energy, which an exponential never reaches
  const std::vector<ConditionSample> zero{{0, 0.0}, {10, 2.0}, {20, 1.0}};
  EXPECT_FALSE(steps_to_condition(zero, 0.5, false, true));
  const std::vector<ConditionSample> decay{{0, 4.0}, {10, 2.0}, {20, 1.0}};
  EXPECT_FALSE(steps_to_condition(decay, 0.0, false, true));
}

TEST(ProtocolEta, ProtocolSumsTheLaterPhases) {
  // 180 steps of this phase, then phases of 20 and 400 steps: 600.
  const std::vector<std::optional<std::uint64_t>> later{20, 400};
  EXPECT_EQ(protocol_steps_left(180.0, later), 600.0);
  EXPECT_EQ(protocol_steps_left(180.0, {}), 180.0);
  const std::vector<std::optional<std::uint64_t>> condition_later{20, std::nullopt};
  EXPECT_FALSE(protocol_steps_left(180.0, condition_later));
  EXPECT_FALSE(protocol_steps_left(std::nullopt, later));
}

TEST(ProtocolEta, Durations) {
  EXPECT_EQ(format_duration(45), "~45 s");
  EXPECT_EQ(format_duration(720), "~12 min");
  EXPECT_EQ(format_duration(12240), "~3.4 h");
}
