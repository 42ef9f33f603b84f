#include "aviary/reconstruct/dbscan.h"

#include <cmath>
#include <limits>
#include <random>
#include <thread>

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

// Blobs of every density, from a few points per grid cell (eps/sqrt(3)) to hundreds, so that
// both the all-core cells and the counted ones occur, for several min_samples.
TEST(Dbscan, DenseAndSparseCellsAgreeWithBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> box(-1, 1);
  std::vector<Eigen::Vector3f> points;
  for (const float spread : {0.001f, 0.005f, 0.01f, 0.02f, 0.04f}) {
    for (int b = 0; b < 3; ++b) {
      std::normal_distribution<float> d(0, spread);
      const Eigen::Vector3f centre(box(rng), box(rng), box(rng));
      for (int k = 0; k < 80; ++k) points.push_back(centre + Eigen::Vector3f(d(rng), d(rng), d(rng)));
    }
  }
  for (int k = 0; k < 150; ++k) points.emplace_back(box(rng), box(rng), box(rng));
  std::shuffle(points.begin(), points.end(), rng);
  int clusters = 0;
  for (const int min_samples : {1, 2, 6, 20, 79}) {
    for (const double eps : {0.005, 0.03, 0.08}) {
      const DbscanOptions options{eps, min_samples};
      const auto fast = Dbscan(points, options);
      ASSERT_EQ(fast, DbscanBruteForce(points, options)) << eps << " " << min_samples;
      clusters += *std::max_element(fast.begin(), fast.end()) + 1;
    }
  }
  EXPECT_GT(clusters, 15 * 5);
}

// A lattice of step h with eps = 3h: many pairs lie exactly eps apart ((3,0,0), (1,2,2) and
// their permutations, exact in binary), across grid cells up to two apart. d <= eps counts.
TEST(Dbscan, PointsExactlyEpsApartAreNeighbours) {
  const float h = 0.125f;
  std::vector<Eigen::Vector3f> points;
  for (int i = -3; i <= 3; ++i) {
    for (int j = -3; j <= 3; ++j) {
      for (int k = -3; k <= 3; ++k) points.emplace_back(h * i - 7.5f, h * j, h * k + 3);
    }
  }
  int ball = 0;  // lattice points within distance 3 of the centre, itself included
  for (int i = -3; i <= 3; ++i) {
    for (int j = -3; j <= 3; ++j) {
      for (int k = -3; k <= 3; ++k) ball += i * i + j * j + k * k <= 9;
    }
  }
  ASSERT_EQ(ball, 123);
  const std::size_t centre = (3 * 7 + 3) * 7 + 3;
  const double eps = 3 * h;
  // The centre is core at min_samples = 123, not at 124; nothing else has 123 neighbours.
  auto labels = Dbscan(points, {eps, ball});
  EXPECT_EQ(labels[centre], 0);
  EXPECT_EQ(labels, DbscanBruteForce(points, {eps, ball}));
  EXPECT_EQ(std::count(labels.begin(), labels.end(), 0), ball);  // the centre and its borders
  labels = Dbscan(points, {eps, ball + 1});
  EXPECT_EQ(std::count(labels.begin(), labels.end(), -1), static_cast<long>(points.size()));
  // Just below 3h the (3,0,0) and (1,2,2) pairs are out: 123 - 6 - 24 neighbours remain.
  const double below = std::nextafter(eps, 0.0);
  labels = Dbscan(points, {below, ball - 30});
  EXPECT_EQ(labels[centre], 0);
  EXPECT_EQ(labels, DbscanBruteForce(points, {below, ball - 30}));
  labels = Dbscan(points, {below, ball - 29});
  EXPECT_EQ(labels, std::vector<int>(points.size(), -1));
  // Two points exactly eps apart along a diagonal, min_samples 2: one cluster, then none.
  const std::vector<Eigen::Vector3f> pair{{-1, 2, 3}, {-1 + h, 2 + 2 * h, 3 - 2 * h}};
  EXPECT_EQ(Dbscan(pair, {eps, 2}), (std::vector<int>{0, 0}));
  EXPECT_EQ(Dbscan(pair, {below, 2}), (std::vector<int>{-1, -1}));
}

// The all-core shortcut relies on any two points of one grid cell being within eps. Clusters
// of copies at both ends of a cell's diagonal (the first end is the grid's origin, the
// cloud's minimum corner), a little more than eps apart: never neighbours.
TEST(Dbscan, PointsJustOverEpsApartAlongACellDiagonalAreNot) {
  const double eps = 0.03;
  for (const double over : {1.0 + 1e-6, 1.0001, 1.001, 1.01, 1.03, 1.06, 1.1}) {
    const float step = static_cast<float>(eps * over / std::sqrt(3.0));
    std::vector<Eigen::Vector3f> points;
    for (int k = 0; k < 3; ++k) points.emplace_back(2, -1, 0.5f);
    for (int k = 0; k < 3; ++k) points.emplace_back(2 + step, -1 + step, 0.5f + step);
    ASSERT_GT((points[0].cast<double>() - points[5].cast<double>()).norm(), eps);
    EXPECT_EQ(Dbscan(points, {eps, 6}), std::vector<int>(6, -1)) << over;
    EXPECT_EQ(Dbscan(points, {eps, 3}), (std::vector<int>{0, 0, 0, 1, 1, 1})) << over;
  }
}

TEST(Dbscan, DuplicatePoints) {
  std::vector<Eigen::Vector3f> points;
  for (int k = 0; k < 5; ++k) points.emplace_back(1, 1, 1);   // indices 0-4
  for (int k = 0; k < 10; ++k) points.emplace_back(0, 0, 0);  // 5-14
  points.emplace_back(0.5f, 0, 0);                              // 15: a border of the ten at eps 0.5
  EXPECT_EQ(Dbscan(points, {0.5, 10}),
            (std::vector<int>{-1, -1, -1, -1, -1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(Dbscan(points, {0.5, 5}),
            (std::vector<int>{0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1}));
  EXPECT_EQ(Dbscan(points, {0.5, 12}), std::vector<int>(points.size(), -1));
  // Duplicates inside a random cloud.
  auto cloud = RandomCloud(11, 4, 40, 50);
  for (int k = 0; k < 60; ++k) cloud.push_back(cloud[k % 7]);
  for (const DbscanOptions options : {DbscanOptions{0.01, 9}, DbscanOptions{0.03, 6}}) {
    EXPECT_EQ(Dbscan(cloud, options), DbscanBruteForce(cloud, options));
  }
}

TEST(Dbscan, MinSamplesOneMakesEveryPointACluster) {
  // Every point is core; clusters are the connected components, numbered by lowest index.
  const std::vector<Eigen::Vector3f> points{{0, 0, 0}, {5, 0, 0}, {0.05f, 0, 0}, {9, 9, 9},
                                            {5, 0.05f, 0}, {0.1f, 0, 0}};
  EXPECT_EQ(Dbscan(points, {0.06, 1}), (std::vector<int>{0, 1, 0, 2, 1, 0}));
  EXPECT_EQ(Dbscan(points, {0.01, 1}), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  const auto cloud = RandomCloud(12, 5, 30, 100);
  EXPECT_EQ(Dbscan(cloud, {0.02, 1}), DbscanBruteForce(cloud, {0.02, 1}));
}

TEST(Dbscan, BorderJoinsTheLowestNumberedCluster) {
  // min_samples 4, eps 1: the border b (x = 0) is within eps of a core of each cluster, exactly
  // 1.0 from A's, 0.9 from B's; it joins whichever cluster has the lower-index core point.
  const std::vector<Eigen::Vector3f> a{{-1.9f, 0, 0}, {-1.9f, 0, 0}, {-1.9f, 0, 0}, {-1, 0, 0}};
  const std::vector<Eigen::Vector3f> b{{0.9f, 0, 0}, {1.8f, 0, 0}, {1.8f, 0, 0}, {1.8f, 0, 0}};
  std::vector<Eigen::Vector3f> points = a;
  points.insert(points.end(), b.begin(), b.end());
  points.emplace_back(0, 0, 0);
  EXPECT_EQ(Dbscan(points, {1.0, 4}), (std::vector<int>{0, 0, 0, 0, 1, 1, 1, 1, 0}));
  points.assign(b.begin(), b.end());
  points.insert(points.end(), a.begin(), a.end());
  points.emplace_back(0, 0, 0);
  EXPECT_EQ(Dbscan(points, {1.0, 4}), (std::vector<int>{0, 0, 0, 0, 1, 1, 1, 1, 0}));
  points.pop_back();
  points.insert(points.begin(), Eigen::Vector3f(0, 0, 0));  // the border first: same rule
  EXPECT_EQ(Dbscan(points, {1.0, 4}), (std::vector<int>{0, 0, 0, 0, 0, 1, 1, 1, 1}));
}

TEST(Dbscan, FarAndNegativeCoordinates) {
  // Far from the origin (float steps of ~1 mm at 1e4 m) and negative.
  auto cloud = RandomCloud(13, 6, 50, 100);
  for (auto& p : cloud) p = p * 3 + Eigen::Vector3f(-1.2e4f, 8e3f, -3e2f);
  for (const DbscanOptions options : {DbscanOptions{0.05, 4}, DbscanOptions{0.1, 8}}) {
    const auto labels = Dbscan(cloud, options);
    EXPECT_EQ(labels, DbscanBruteForce(cloud, options));
    EXPECT_GE(*std::max_element(labels.begin(), labels.end()), 2);
  }
}

TEST(Dbscan, CloudsWiderThanTheFineGridStayExact) {
  // More than 2^20 cells of eps/sqrt(3) on an axis: the grid coarsens, every pair is tested.
  auto cloud = RandomCloud(14, 4, 40, 40);
  auto far = RandomCloud(15, 3, 40, 20);
  for (auto& p : far) p += Eigen::Vector3f(4e4f, -2e4f, 1e4f);
  cloud.insert(cloud.end(), far.begin(), far.end());
  const DbscanOptions options{0.03, 5};
  auto labels = Dbscan(cloud, options);
  EXPECT_EQ(labels, DbscanBruteForce(cloud, options));
  EXPECT_GE(*std::max_element(labels.begin(), labels.end()), 3);
  // Extreme: points near +-1e30 and a blob at the origin.
  std::vector<Eigen::Vector3f> extreme{{1e30f, 0, 0}, {1e30f, 0, 0}, {-1e30f, 1e30f, 0},
                                       {0, 0, 0},     {0.1f, 0, 0}, {0, 0.1f, 0}};
  EXPECT_EQ(Dbscan(extreme, {0.15, 2}), (std::vector<int>{0, 0, -1, 1, 1, 1}));
  EXPECT_EQ(Dbscan(extreme, {0.15, 2}), DbscanBruteForce(extreme, {0.15, 2}));
}

TEST(Dbscan, EmptyAllNoiseAndNonFinite) {
  EXPECT_TRUE(Dbscan({}, {0.03, 6}).empty());
  std::vector<Eigen::Vector3f> sparse;
  for (int k = 0; k < 50; ++k) sparse.emplace_back(0.1f * k, -0.2f * k, 0.05f * k);
  EXPECT_EQ(Dbscan(sparse, {0.03, 2}), std::vector<int>(sparse.size(), -1));
  EXPECT_EQ(Dbscan(sparse, {0.03, 1}).back(), 49);  // each its own cluster
  auto cloud = RandomCloud(16, 3, 40, 20);
  EXPECT_EQ(Dbscan(cloud, {0.03, 1000}), std::vector<int>(cloud.size(), -1));
  // NaN and infinite coordinates are within eps of nothing, themselves included: noise, and
  // the other points are clustered as without them.
  const auto clean = Dbscan(cloud, {0.03, 5});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  auto dirty = cloud;
  dirty.insert(dirty.begin() + 3, Eigen::Vector3f(nan, 0, 0));
  dirty.push_back(Eigen::Vector3f(inf, inf, inf));
  dirty.push_back(Eigen::Vector3f(0, -inf, 0));
  auto expected = clean;
  expected.insert(expected.begin() + 3, -1);
  expected.push_back(-1);
  expected.push_back(-1);
  EXPECT_EQ(Dbscan(dirty, {0.03, 5}), expected);
  EXPECT_EQ(DbscanBruteForce(dirty, {0.03, 5}), expected);
  EXPECT_EQ(Dbscan({Eigen::Vector3f(nan, nan, nan)}, {0.03, 1}), std::vector<int>{-1});
}

TEST(Dbscan, NoStateCarriesOverBetweenCallsOrThreads) {
  // The per-thread buffers keep capacity only: a big cloud, a small one, the big one again,
  // and the big one on another thread give the same labels.
  const auto big = RandomCloud(17, 10, 100, 300);
  const auto small = RandomCloud(18, 2, 20, 10);
  const DbscanOptions options{0.03, 6};
  const auto first = Dbscan(big, options);
  const auto small_labels = Dbscan(small, options);
  EXPECT_EQ(small_labels, DbscanBruteForce(small, options));
  EXPECT_EQ(Dbscan(big, options), first);
  std::vector<int> other;
  std::thread([&] { other = Dbscan(big, options); }).join();
  EXPECT_EQ(other, first);
  EXPECT_EQ(first, DbscanBruteForce(big, options));
}

TEST(Dbscan, BadOptionsAreInputErrors) {
  EXPECT_NE(testing::ErrorOf([] { Dbscan({}, {std::nan(""), 5}); }).find("eps"), std::string::npos);
  EXPECT_NE(testing::ErrorOf([] { Dbscan({}, {0.1, 0}); }).find("min_samples"), std::string::npos);
}

}  // namespace
}  // namespace aviary
