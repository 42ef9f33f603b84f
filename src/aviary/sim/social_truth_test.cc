// The social analysis run on the simulator's annotations recovers the social structure the
// behaviour model followed (issue 6): every true pair bond and no false one, and the
// David's-score order of the males with Kendall tau >= 0.8 with the true order, on 15
// simulated minutes of each of three seeds.
#include <algorithm>

#include <gtest/gtest.h>

#include "aviary/sim/annotate.h"
#include "aviary/sim/behaviour.h"
#include "aviary/social/from_sequences.h"

namespace aviary {
namespace {

double KendallTau(const std::vector<long>& a, const std::vector<long>& b) {
  // Both are orders of the same items; tau = (concordant - discordant) / pairs.
  auto position = [](const std::vector<long>& order, long item) {
    return std::find(order.begin(), order.end(), item) - order.begin();
  };
  long concordant = 0, discordant = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = i + 1; j < a.size(); ++j) {
      const bool same = (position(b, a[i]) < position(b, a[j]));
      (same ? concordant : discordant)++;
    }
  }
  return static_cast<double>(concordant - discordant) / (concordant + discordant);
}

TEST(SocialTruth, FifteenMinutesRecoverBondsAndDominance) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const AviaryScene scene = MakeReferenceAviary();
    const auto flock = MakeFlock(15, 6, seed);
    constexpr double kFps = 40;
    const long frames = 900 * 40;
    const BehaviourTruth truth = SimulateBehaviour(scene, flock, BehaviourOptions{}, frames, kFps, seed);
    const auto sequences = DeriveWildSequences(truth.poses, truth.periods);
    SocialInput in;
    in.fps = kFps;
    in.last_frame = frames - 1;
    for (const auto& b : flock) in.birds.push_back({b.id, b.name(), b.sex});
    in.periods = PeriodsFromSequences(
        sequences, [](const WildSequence& s) { return s.kind == SequenceKind::kStationary; },
        "sim");
    for (const auto& s : DeriveSongs(truth.poses)) in.songs.push_back({s.bird, s.frame, "sim"});
    const SocialOptions options;
    const InteractionSet set = DetectInteractions(in, options);
    const auto bonds = FindPairBonds(in, set, options);
    std::vector<std::pair<long, long>> found, expected;
    for (const auto& b : bonds) {
      found.emplace_back(b.female.value(), b.male.value());
      std::printf("  bond %ld-%ld share %.2f songs %ld of %ld\n", b.female.value(), b.male.value(),
                  b.share, b.songs, b.total);
    }
    for (const auto& [f, m] : truth.social.pair_bonds) expected.emplace_back(f.value(), m.value());
    std::sort(found.begin(), found.end());
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(found, expected) << "seed " << seed;

    const auto rows = Dominance(in, set, options);
    std::vector<std::pair<double, long>> males;
    for (const auto& r : rows) {
      if (flock[r.bird.value()].sex == Sex::kMale) males.emplace_back(-r.davids_score, r.bird.value());
    }
    std::sort(males.begin(), males.end());
    std::vector<long> by_score, true_order;
    for (const auto& [score, id] : males) by_score.push_back(id);
    for (auto m : truth.social.dominance) true_order.push_back(m.value());
    const double tau = KendallTau(by_score, true_order);
    std::printf("seed %d: %zu bonds found (%zu true), %zu displacements, tau %.3f\n",
                static_cast<int>(seed), found.size(), expected.size(), set.displacements.size(),
                tau);
    EXPECT_GE(tau, 0.8) << "seed " << seed;
  }
}

}  // namespace
}  // namespace aviary
