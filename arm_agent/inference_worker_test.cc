#include "arm_agent/inference_worker.h"

#include <gtest/gtest.h>

#include <memory>

#include "arm_agent/counting_policy_for_test.h"

namespace drc::arm {
namespace {

TEST(PolicyHandoverTest, AnOfferedPolicyTakesOverOnlyAtTheNextInference) {
  auto first = std::make_shared<CountingPolicy>("v1");
  auto second = std::make_shared<CountingPolicy>("v2");
  PolicyHandover policies(first);
  EXPECT_TRUE(policies.has_policy());
  policies.Offer(second);
  EXPECT_EQ(policies.Active(), first);
  EXPECT_EQ(policies.Newest(), second);
  EXPECT_EQ(policies.TakeForInference(), second);
  EXPECT_EQ(policies.Active(), second);
  EXPECT_EQ(policies.TakeForInference(), second);
}

TEST(PolicyHandoverTest, WithoutAPolicyNothingRuns) {
  PolicyHandover policies(nullptr);
  EXPECT_FALSE(policies.has_policy());
  InferenceRunner runner;
  const InferenceResult result = runner.Run(InferenceRequest{}, policies.TakeForInference());
  EXPECT_FALSE(result.ok);
  EXPECT_EQ(result.policy, nullptr);
}

TEST(InferenceRunnerTest, KeepsTheEpisodeStateUntilTheEpisodeOrThePolicyChanges) {
  auto first = std::make_shared<CountingPolicy>("v1");
  auto second = std::make_shared<CountingPolicy>("v2");
  InferenceRunner runner;
  InferenceRequest request;
  request.step = 7;
  request.episode_serial = 1;
  InferenceResult result = runner.Run(request, first);
  ASSERT_TRUE(result.ok);
  EXPECT_EQ(result.chunk.first_step, 7);
  EXPECT_EQ(result.chunk.length, 1);
  EXPECT_EQ(runner.Run(request, first).chunk.length, 2);
  request.episode_serial = 2;
  EXPECT_EQ(runner.Run(request, first).chunk.length, 1);
  EXPECT_EQ(first->episodes_started, 2);
  result = runner.Run(request, second);
  EXPECT_EQ(result.chunk.length, 1);
  EXPECT_EQ(result.policy, second);
  EXPECT_EQ(second->episodes_started, 1);
}

}  // namespace
}  // namespace drc::arm
