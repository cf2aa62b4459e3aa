#include "policy_service/batch_sampler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

namespace drc::policy {
namespace {

TEST(BatchSamplerTest, HalfOfEveryBatchFromEachPoolWhateverTheirSizes) {
  // 20 demos' worth of samples against one corrected episode's worth.
  BatchSampler sampler(8000, 300, 256, 7);
  EXPECT_EQ(sampler.BatchesPerEpoch(), (8000 + 300 + 255) / 256);
  std::vector<int64_t> demo, corrected;
  int64_t demo_total = 0, corrected_total = 0;
  for (int b = 0; b < 2000; ++b) {
    sampler.NextBatch(demo, corrected);
    ASSERT_EQ(demo.size(), 128u);
    ASSERT_EQ(corrected.size(), 128u);
    for (int64_t i : demo) ASSERT_LT(i, 8000);
    for (int64_t i : corrected) ASSERT_LT(i, 300);
    demo_total += demo.size();
    corrected_total += corrected.size();
  }
  EXPECT_DOUBLE_EQ(static_cast<double>(corrected_total) / (demo_total + corrected_total), 0.5);
}

TEST(BatchSamplerTest, OddBatchesAlternateTheExtraSample) {
  BatchSampler sampler(1000, 40, 33, 1);
  std::vector<int64_t> demo, corrected;
  int64_t demo_total = 0, corrected_total = 0;
  for (int b = 0; b < 1001; ++b) {
    sampler.NextBatch(demo, corrected);
    ASSERT_EQ(demo.size() + corrected.size(), 33u);
    ASSERT_LE(std::max(demo.size(), corrected.size()) - std::min(demo.size(), corrected.size()),
              1u);
    demo_total += demo.size();
    corrected_total += corrected.size();
  }
  const double fraction = static_cast<double>(corrected_total) / (demo_total + corrected_total);
  EXPECT_NEAR(fraction, 0.5, 1.0 / 33.0 / 1001.0 + 1e-12);
}

TEST(BatchSamplerTest, EachPoolIsDrawnWithoutReplacementWithinAPass) {
  BatchSampler sampler(100, 64, 32, 3);
  std::vector<int64_t> demo, corrected;
  std::multiset<int64_t> demo_seen, corrected_seen;
  // 100 demo draws take 6.25 batches of 16; 64 corrected draws take exactly 4.
  for (int b = 0; b < 4; ++b) {
    sampler.NextBatch(demo, corrected);
    demo_seen.insert(demo.begin(), demo.end());
    corrected_seen.insert(corrected.begin(), corrected.end());
  }
  EXPECT_EQ(std::set<int64_t>(corrected_seen.begin(), corrected_seen.end()).size(), 64u);
  EXPECT_EQ(std::set<int64_t>(demo_seen.begin(), demo_seen.end()).size(), 64u);
}

TEST(BatchSamplerTest, OnePoolAloneFillsTheWholeBatch) {
  BatchSampler only_demos(500, 0, 64, 5);
  std::vector<int64_t> demo, corrected;
  only_demos.NextBatch(demo, corrected);
  EXPECT_EQ(demo.size(), 64u);
  EXPECT_TRUE(corrected.empty());
  BatchSampler only_corrected(0, 10, 64, 5);
  only_corrected.NextBatch(demo, corrected);
  EXPECT_TRUE(demo.empty());
  EXPECT_EQ(corrected.size(), 64u);
  EXPECT_EQ(only_corrected.BatchesPerEpoch(), 1);
}

TEST(BatchSamplerTest, DeterministicForASeed) {
  auto draw = [](uint64_t seed) {
    BatchSampler sampler(300, 30, 16, seed);
    std::vector<int64_t> all, demo, corrected;
    for (int b = 0; b < 50; ++b) {
      sampler.NextBatch(demo, corrected);
      all.insert(all.end(), demo.begin(), demo.end());
      all.insert(all.end(), corrected.begin(), corrected.end());
    }
    return all;
  };
  EXPECT_EQ(draw(11), draw(11));
  EXPECT_NE(draw(11), draw(12));
}

TEST(BatchSamplerTest, ProportionalDrawsEverySampleOncePerPass) {
  // 563 demo samples against 3888 corrected ones (harvest's round 3 from 5 demonstrations).
  constexpr int64_t kDemos = 563, kCorrected = 3888, kBatch = 256;
  BatchSampler sampler(kDemos, kCorrected, kBatch, 9, BatchMixing::kProportional);
  ASSERT_EQ(sampler.BatchesPerEpoch(), (kDemos + kCorrected + kBatch - 1) / kBatch);
  std::vector<int64_t> demo, corrected;
  std::multiset<int64_t> demo_seen, corrected_seen;
  // 4451 samples: 17 full batches and 99 samples of the 18th belong to the first pass.
  for (int b = 0; b < 17; ++b) {
    sampler.NextBatch(demo, corrected);
    ASSERT_EQ(demo.size() + corrected.size(), static_cast<size_t>(kBatch));
    for (int64_t i : demo) ASSERT_LT(i, kDemos);
    for (int64_t i : corrected) ASSERT_LT(i, kCorrected);
    demo_seen.insert(demo.begin(), demo.end());
    corrected_seen.insert(corrected.begin(), corrected.end());
  }
  // No sample twice within the pass, and the pools' shares follow their sizes.
  EXPECT_EQ(std::set<int64_t>(demo_seen.begin(), demo_seen.end()).size(), demo_seen.size());
  EXPECT_EQ(std::set<int64_t>(corrected_seen.begin(), corrected_seen.end()).size(),
            corrected_seen.size());
  const double share = static_cast<double>(corrected_seen.size()) / (17 * kBatch);
  EXPECT_NEAR(share, static_cast<double>(kCorrected) / (kDemos + kCorrected), 0.02);
}

TEST(BatchSamplerTest, ProportionalWithOnePoolIsThatPool) {
  BatchSampler sampler(0, 40, 16, 2, BatchMixing::kProportional);
  std::vector<int64_t> demo, corrected;
  sampler.NextBatch(demo, corrected);
  EXPECT_TRUE(demo.empty());
  EXPECT_EQ(corrected.size(), 16u);
}

TEST(BatchSamplerTest, TheMixingChangesWhatIsDrawn) {
  auto corrected_share = [](BatchMixing mixing) {
    BatchSampler sampler(900, 100, 50, 4, mixing);
    std::vector<int64_t> demo, corrected;
    int64_t total = 0;
    for (int b = 0; b < 200; ++b) {
      sampler.NextBatch(demo, corrected);
      total += static_cast<int64_t>(corrected.size());
    }
    return static_cast<double>(total) / (200 * 50);
  };
  EXPECT_DOUBLE_EQ(corrected_share(BatchMixing::kEqual), 0.5);
  EXPECT_NEAR(corrected_share(BatchMixing::kProportional), 0.1, 1e-12);  // 10 whole passes
}

}  // namespace
}  // namespace drc::policy
