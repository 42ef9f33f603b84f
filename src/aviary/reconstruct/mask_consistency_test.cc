#include <gtest/gtest.h>

#include "aviary/reconstruct/methods.h"

namespace aviary::reconstruct_internal {
namespace {

// `count` points around `centre` (a 1 cm lattice), all from one mask pair.
void AddPoints(SourcedCloud* cloud, std::vector<int>* labels, int label, Eigen::Vector3f centre,
               int count, PointSource source) {
  for (int k = 0; k < count; ++k) {
    cloud->points.push_back(centre + 0.01f * Eigen::Vector3f(k % 3 - 1, (k / 3) % 3 - 1, k / 9 % 3 - 1));
    cloud->sources.push_back(source);
    if (labels) labels->push_back(label);
  }
}

PointSource Pair(int va, int ma, int vb, int mb) {
  return {static_cast<std::uint8_t>(va), static_cast<std::uint8_t>(vb),
          static_cast<std::uint16_t>(ma), static_cast<std::uint16_t>(mb)};
}

int Clusters(const std::vector<int>& labels) {
  int n = 0;
  for (int l : labels) n = std::max(n, l + 1);
  return n;
}

TEST(KeepStrongMaskPairs, DropsMaskPairsWithFewPointsAgainstTheirMasksBest) {
  SourcedCloud cloud;
  AddPoints(&cloud, nullptr, 0, {1, 1, 1}, 100, Pair(0, 0, 1, 0));  // bird 0
  AddPoints(&cloud, nullptr, 0, {2, 1, 1}, 80, Pair(0, 1, 1, 1));   // bird 1
  AddPoints(&cloud, nullptr, 0, {3, 1, 1}, 30, Pair(0, 0, 1, 1));   // crossing: 30 < 0.5 * 100
  AddPoints(&cloud, nullptr, 0, {4, 1, 1}, 45, Pair(0, 2, 1, 0));   // 45 < 0.5 * 100 (of mask b 0)
  AddPoints(&cloud, nullptr, 0, {5, 1, 1}, 60, Pair(0, 1, 1, 2));   // 60 >= 0.5 * 80 and its b alone
  KeepStrongMaskPairs(0.5, &cloud);
  ASSERT_EQ(cloud.points.size(), 240u);
  ASSERT_EQ(cloud.sources.size(), 240u);
  EXPECT_EQ(cloud.sources[0].mask_a, 0);
  EXPECT_EQ(cloud.sources[100].mask_a, 1);
  EXPECT_EQ(cloud.sources[180].mask_b, 2);
  EXPECT_FLOAT_EQ(cloud.points[180].x(), 5 - 0.01f);  // the points travel with their sources
  KeepStrongMaskPairs(1.0, &cloud);  // only each mask's best pair
  EXPECT_EQ(cloud.points.size(), 100u + 80u);
}

TEST(DropSmallClusters, RenumbersWhatIsLeft) {
  std::vector<int> labels = {0, 0, 1, 2, 2, 2, -1, 1, 2};
  DropSmallClusters(3, &labels);
  EXPECT_EQ(labels, (std::vector<int>{-1, -1, -1, 0, 0, 0, -1, -1, 0}));
}

TEST(SplitByMasks, SplitsNeighboursTwoViewsSeparate) {
  // Two birds 12 cm apart in one DBSCAN cluster. Views 0 and 1 see them as masks 0/1 and
  // 3/4; view 2 sees one mask (5) over both.
  SourcedCloud cloud;
  std::vector<int> labels;
  AddPoints(&cloud, &labels, 0, {1.00f, 1, 1}, 40, Pair(0, 0, 1, 3));
  AddPoints(&cloud, &labels, 0, {1.12f, 1, 1}, 40, Pair(0, 1, 1, 4));
  AddPoints(&cloud, &labels, 0, {1.00f, 1, 1}, 30, Pair(1, 3, 2, 5));
  AddPoints(&cloud, &labels, 0, {1.12f, 1, 1}, 30, Pair(1, 4, 2, 5));
  std::vector<int> split = labels;
  SplitByMasks(cloud.points, cloud.sources, 3, 20, 2, &split);
  ASSERT_EQ(Clusters(split), 2);
  // Each bird's points in one part, whatever pair they came from.
  for (int k = 0; k < 140; ++k) {
    const bool first = cloud.points[k].x() < 1.06f;
    EXPECT_EQ(split[k], split[first ? 0 : 40]) << k;
  }
  EXPECT_NE(split[0], split[40]);
  // Asking three views to agree: only two do, the cluster stays whole.
  std::vector<int> whole = labels;
  SplitByMasks(cloud.points, cloud.sources, 3, 20, 3, &whole);
  EXPECT_EQ(whole, labels);
}

TEST(SplitByMasks, KeepsABirdCutInTwoByOneView) {
  // View 0's detector cut one bird into masks 0 and 1; views 1 and 2 see one mask each.
  SourcedCloud cloud;
  std::vector<int> labels;
  AddPoints(&cloud, &labels, 0, {1.00f, 1, 1}, 40, Pair(0, 0, 1, 3));
  AddPoints(&cloud, &labels, 0, {1.05f, 1, 1}, 40, Pair(0, 1, 1, 3));
  AddPoints(&cloud, &labels, 0, {1.00f, 1, 1}, 30, Pair(0, 0, 2, 5));
  AddPoints(&cloud, &labels, 0, {1.05f, 1, 1}, 30, Pair(0, 1, 2, 5));
  std::vector<int> out = labels;
  SplitByMasks(cloud.points, cloud.sources, 3, 20, 2, &out);
  EXPECT_EQ(out, labels);
  // Too few points in the second mask: nothing to split even when views would agree.
  std::vector<int> few = {0, 0, 0};
  SplitByMasks({{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, {Pair(0, 0, 1, 0), Pair(0, 1, 1, 1), Pair(0, 0, 1, 0)},
               2, 20, 2, &few);
  EXPECT_EQ(few, (std::vector<int>{0, 0, 0}));
}

TEST(MergeByMasks, JoinsPiecesOfOneBirdNotNeighbours) {
  SourcedCloud cloud;
  std::vector<int> labels;
  AddPoints(&cloud, &labels, 0, {1.00f, 1, 1}, 30, Pair(0, 0, 1, 0));  // bird A, piece 1
  AddPoints(&cloud, &labels, 1, {1.08f, 1, 1}, 30, Pair(0, 0, 2, 0));  // bird A, piece 2
  AddPoints(&cloud, &labels, 2, {1.15f, 1, 1}, 30, Pair(0, 1, 1, 1));  // bird B: other masks
  AddPoints(&cloud, &labels, 3, {2.00f, 1, 1}, 30, Pair(0, 0, 1, 0));  // A's masks, but far
  AddPoints(&cloud, &labels, 4, {1.05f, 1, 1}, 30, Pair(3, 0, 4, 0));  // no view in common with A
  MergeByMasks(cloud.points, cloud.sources, 5, 0.25, &labels);
  EXPECT_EQ(Clusters(labels), 4);
  EXPECT_EQ(labels[0], labels[30]);
  EXPECT_NE(labels[0], labels[60]);
  EXPECT_NE(labels[0], labels[90]);
  EXPECT_NE(labels[0], labels[120]);
  EXPECT_EQ(labels[0], 0);  // numbered by first appearance
  EXPECT_EQ(labels[60], 1);
}

TEST(DropCrossings, DropsWhatALargerClusterExplainsKeepsNeighbours) {
  // Cluster 0, a bird: masks 1 of views 0, 1, 2 (pairs 0-1 and 1-2). Cluster 1: its masks of
  // views 0 and 1 meeting mask 5 of view 2 (a crossing). Cluster 2: a neighbour that views
  // 1 and 2 tell apart (masks 3, 6), view 0 not (mask 1 over both). Cluster 3: mask 1 of view
  // 0 with masks of views 3 and 4 the bird has no points in (one view shared).
  SourcedCloud cloud;
  std::vector<int> labels;
  AddPoints(&cloud, &labels, 0, {1.0f, 1, 1}, 60, Pair(0, 1, 1, 1));
  AddPoints(&cloud, &labels, 0, {1.0f, 1, 1}, 60, Pair(1, 1, 2, 1));
  AddPoints(&cloud, &labels, 1, {1.2f, 1, 1}, 20, Pair(0, 1, 1, 1));
  AddPoints(&cloud, &labels, 1, {1.2f, 1, 1}, 30, Pair(1, 1, 2, 5));
  AddPoints(&cloud, &labels, 2, {1.5f, 1, 1}, 40, Pair(0, 1, 1, 3));
  AddPoints(&cloud, &labels, 2, {1.5f, 1, 1}, 40, Pair(1, 3, 2, 6));
  AddPoints(&cloud, &labels, 3, {2.0f, 1, 1}, 30, Pair(0, 1, 3, 2));
  AddPoints(&cloud, &labels, 3, {2.0f, 1, 1}, 30, Pair(3, 2, 4, 2));
  const std::vector<int> before = labels;
  DropCrossings(cloud.sources, 5, 0, &labels);  // off
  EXPECT_EQ(labels, before);
  DropCrossings(cloud.sources, 5, 2, &labels);
  ASSERT_EQ(Clusters(labels), 3);
  for (int k = 0; k < 120; ++k) EXPECT_EQ(labels[k], 0);
  for (int k = 120; k < 170; ++k) EXPECT_EQ(labels[k], -1) << k;  // the crossing
  for (int k = 170; k < 250; ++k) EXPECT_EQ(labels[k], 1);         // the neighbour
  for (int k = 250; k < 310; ++k) EXPECT_EQ(labels[k], 2);
  // Asking for three shared views keeps the crossing (it shares two).
  labels = before;
  DropCrossings(cloud.sources, 5, 3, &labels);
  EXPECT_EQ(Clusters(labels), 4);
}

TEST(DropExplained, DropsACrossingOfSeveralBirdsMasksKeepsBirdsWithAMaskOfTheirOwn) {
  // Birds 0, 1, 2: masks 0, 1, 2 of views 0..2 each (pairs 0-1, 1-2). Cluster 3: mask 0 of
  // view 0, mask 1 of view 1, mask 2 of view 2, one bird's each (where their rays meet).
  // Cluster 4: a smaller bird sharing bird 0's mask in view 0 (they overlap there) but with
  // masks of its own (3) in views 1 and 2.
  SourcedCloud cloud;
  std::vector<int> labels;
  for (int b = 0; b < 3; ++b) {
    AddPoints(&cloud, &labels, b, {1.0f + b, 1, 1}, 50, Pair(0, b, 1, b));
    AddPoints(&cloud, &labels, b, {1.0f + b, 1, 1}, 50, Pair(1, b, 2, b));
  }
  AddPoints(&cloud, &labels, 3, {5.0f, 1, 1}, 30, Pair(0, 0, 1, 1));
  AddPoints(&cloud, &labels, 3, {5.0f, 1, 1}, 30, Pair(1, 1, 2, 2));
  AddPoints(&cloud, &labels, 4, {1.1f, 1, 1}, 40, Pair(0, 0, 1, 3));
  AddPoints(&cloud, &labels, 4, {1.1f, 1, 1}, 40, Pair(1, 3, 2, 3));
  const std::vector<int> before = labels;
  // The crossing rule keeps cluster 3: no one larger cluster shares two of its views.
  DropCrossings(cloud.sources, 3, 2, &labels);
  EXPECT_EQ(labels, before);
  DropExplained(cloud.sources, 3, 0, &labels);  // off
  EXPECT_EQ(labels, before);
  DropExplained(cloud.sources, 3, 2, &labels);
  ASSERT_EQ(Clusters(labels), 4);
  for (int k = 0; k < 300; ++k) EXPECT_EQ(labels[k], k / 100);
  for (int k = 300; k < 360; ++k) EXPECT_EQ(labels[k], -1) << k;  // the crossing
  for (int k = 360; k < 440; ++k) EXPECT_EQ(labels[k], 3);        // the overlapped bird
  // It uses three views: asking for four keeps it.
  labels = before;
  DropExplained(cloud.sources, 3, 4, &labels);
  EXPECT_EQ(labels, before);
}

TEST(DropUnownedClusters, DropsCrossingsAndFragmentsKeepsSharedMasks) {
  SourcedCloud cloud;
  std::vector<int> labels;
  // Bird A: masks 0 of views 0, 1, 2. Bird B: masks 1 of views 0, 1, 2.
  for (auto [v, w] : {std::pair{0, 1}, {0, 2}, {1, 2}}) {
    AddPoints(&cloud, &labels, 0, {1, 1, 1}, 40, Pair(v, 0, w, 0));
    AddPoints(&cloud, &labels, 1, {2, 1, 1}, 40, Pair(v, 1, w, 1));
  }
  // A crossing of A's ray in view 0 and B's in view 1, and a fragment of A: masks owned elsewhere.
  AddPoints(&cloud, &labels, 2, {3, 1, 1}, 25, Pair(0, 0, 1, 1));
  AddPoints(&cloud, &labels, 3, {1.2f, 1, 1}, 25, Pair(0, 0, 2, 0));
  // Bird C behind B in view 2 (B's mask 1 covers both), alone in views 3 and 4.
  AddPoints(&cloud, &labels, 4, {2.1f, 1, 1}, 40, Pair(2, 1, 3, 0));
  AddPoints(&cloud, &labels, 4, {2.1f, 1, 1}, 40, Pair(3, 0, 4, 0));
  std::vector<int> out = labels;
  DropUnownedClusters(cloud.sources, 2, 0.5, &out);
  EXPECT_EQ(Clusters(out), 3);
  EXPECT_EQ(out[0], 0);    // A
  EXPECT_EQ(out[40], 1);   // B
  EXPECT_EQ(out[240], -1);  // the crossing
  EXPECT_EQ(out[265], -1);  // the fragment
  EXPECT_EQ(out[290], 2);  // C
  // C holds half of the points of B's mask in view 2, so it owns views 2, 3 and 4; with
  // own_share 1 only the largest cluster owns a mask, C owns two views and a third is asked.
  out = labels;
  DropUnownedClusters(cloud.sources, 3, 0.5, &out);
  EXPECT_EQ(Clusters(out), 3);
  out = labels;
  DropUnownedClusters(cloud.sources, 2, 1.0, &out);
  EXPECT_EQ(Clusters(out), 3);
  out = labels;
  DropUnownedClusters(cloud.sources, 3, 1.0, &out);
  EXPECT_EQ(Clusters(out), 2);
  EXPECT_EQ(out[290], -1);
}

}  // namespace
}  // namespace aviary::reconstruct_internal
