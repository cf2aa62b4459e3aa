#include "policy_service/noise_schedule.h"

#include <gtest/gtest.h>

namespace drc::policy {
namespace {

TEST(NoiseScheduleTest, SquaredCosineMatchesClosedForm) {
  const NoiseSchedule schedule = NoiseSchedule::SquaredCosine(100);
  ASSERT_EQ(schedule.train_timesteps(), 100);
  // Values of 1 - alpha_bar((t+1)/T) / alpha_bar(t/T), computed independently in double.
  EXPECT_NEAR(schedule.betas()[0], 0.0006312815983416931, 1e-12);
  EXPECT_NEAR(schedule.betas()[49], 0.030593124281670048, 1e-12);
  EXPECT_NEAR(schedule.betas()[98], 0.7499392803846627, 1e-12);
  EXPECT_DOUBLE_EQ(schedule.betas()[99], 0.999);  // capped
  EXPECT_NEAR(schedule.alphas_cumprod()[99], 2.4285722793500615e-07, 1e-15);
}

TEST(NoiseScheduleTest, CumulativeProductDecreasesFromOne) {
  const NoiseSchedule schedule = NoiseSchedule::SquaredCosine(100);
  double previous = 1.0;
  for (int t = 0; t < 100; ++t) {
    EXPECT_GT(schedule.betas()[t], 0.0);
    EXPECT_LT(schedule.alphas_cumprod()[t], previous);
    EXPECT_NEAR(schedule.alphas_cumprod()[t], previous * (1.0 - schedule.betas()[t]), 1e-15);
    previous = schedule.alphas_cumprod()[t];
  }
}

TEST(NoiseScheduleTest, DdimTimestepsUseLeadingSpacing) {
  const NoiseSchedule schedule = NoiseSchedule::SquaredCosine(100);
  EXPECT_EQ(schedule.DdimTimesteps(10), (std::vector<int>{90, 80, 70, 60, 50, 40, 30, 20, 10, 0}));
  EXPECT_EQ(schedule.DdimTimesteps(8), (std::vector<int>{84, 72, 60, 48, 36, 24, 12, 0}));
  EXPECT_EQ(schedule.DdimTimesteps(1), (std::vector<int>{0}));
  EXPECT_EQ(schedule.DdimTimesteps(100).front(), 99);
  EXPECT_EQ(schedule.DdimTimesteps(500).size(), 100u);  // clamped to T
}

}  // namespace
}  // namespace drc::policy
