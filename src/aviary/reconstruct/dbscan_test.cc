#include "aviary/reconstruct/dbscan.h"

#include <random>

#include <gtest/gtest.h>

#include "aviary/util/testing.h"

namespace aviary {
namespace {

// Blobs of points (birds) plus uniform noise, seeded.
std::vector<Eigen::Vector3f> RandomCloud(unsigned seed, int blobs, int per_blob, int noise) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> box(0, 1);
  std::normal_distribution<float> spread(0, 0.02f);
  std::vector<Eigen::Vector3f> points;
  for (int b = 0; b < blobs; ++b) {
    const Eigen::Vector3f centre(box(rng), box(rng), box(rng));
    for (int k = 0; k < per_blob; ++k) {
      points.push_back(centre + Eigen::Vector3f(spread(rng), spread(rng), spread(rng)));
    }
  }
  for (int k = 0; k < noise; ++k) points.emplace_back(box(rng), box(rng), box(rng));
  std::shuffle(points.begin(), points.end(), rng);
  return points;
}

TEST(Dbscan, AgreesWithBruteForceLabelForLabel) {
  // Same core/border rule and numbering, so the labels must be equal, not only equivalent.
  int clusters_seen = 0, borders_shared = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const auto points = RandomCloud(seed, 8, 60, 200);
    for (const DbscanOptions options : {DbscanOptions{0.02, 5}, DbscanOptions{0.04, 10},
                                        DbscanOptions{0.1, 3}}) {
      const auto fast = Dbscan(points, options);
      const auto slow = DbscanBruteForce(points, options);
      ASSERT_EQ(fast, slow) << "seed " << seed << " eps " << options.eps;
      clusters_seen += *std::max_element(fast.begin(), fast.end()) + 1;
      borders_shared += std::count(fast.begin(), fast.end(), -1) > 0;
    }
  }
  EXPECT_GT(clusters_seen, 18 * 3);  // the cases hold clusters and noise, not one blob
  EXPECT_GT(borders_shared, 0);
}

TEST(Dbscan, TwoBlobsAndAnOutlier) {
  std::vector<Eigen::Vector3f> points;
  for (int k = 0; k < 10; ++k) points.emplace_back(0.001f * k, 0, 0);
  for (int k = 0; k < 10; ++k) points.emplace_back(1 + 0.001f * k, 0, 0);
  points.emplace_back(0.5f, 0.5f, 0.5f);
  const auto labels = Dbscan(points, {0.01, 5});
  for (int k = 0; k < 10; ++k) EXPECT_EQ(labels[k], 0);
  for (int k = 10; k < 20; ++k) EXPECT_EQ(labels[k], 1);
  EXPECT_EQ(labels[20], -1);
  EXPECT_TRUE(Dbscan({}, {0.01, 5}).empty());
}

TEST(Dbscan, BadOptionsAreInputErrors) {
  EXPECT_NE(testing::ErrorOf([] { Dbscan({}, {std::nan(""), 5}); }).find("eps"), std::string::npos);
  EXPECT_NE(testing::ErrorOf([] { Dbscan({}, {0.1, 0}); }).find("min_samples"), std::string::npos);
}

}  // namespace
}  // namespace aviary
