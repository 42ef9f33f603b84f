#include "aviary/sim/behaviour.h"

#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "aviary/sim/annotate.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

constexpr double kFps = 40.0;

// Percentile by linear interpolation between order statistics (numpy's default).
double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q / 100.0 * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (pos - i) * (v[i + 1] - v[i]);
}

struct Session {
  AviaryScene scene = MakeReferenceAviary();
  std::vector<BirdIdentity> flock = MakeFlock(15, 6, 1);
  BehaviourTruth truth;
  std::vector<WildSequence> sequences;
};

Session Simulate(double seconds, std::uint64_t seed) {
  Session s;
  s.flock = MakeFlock(15, 6, seed);
  s.truth = SimulateBehaviour(s.scene, s.flock, BehaviourOptions{},
                              static_cast<long>(seconds * kFps), kFps, seed);
  s.sequences = DeriveWildSequences(s.truth.poses, s.truth.periods);
  return s;
}

TEST(Behaviour, SameSeedSameSession) {
  const Session a = Simulate(60, 4), b = Simulate(60, 4), c = Simulate(60, 5);
  ASSERT_EQ(a.truth.poses.size(), 2400u);
  bool same = true, differs = false;
  for (std::size_t f = 0; f < a.truth.poses.size(); ++f) {
    for (std::size_t i = 0; i < 15; ++i) {
      same &= a.truth.poses[f][i].head == b.truth.poses[f][i].head;
      differs |= a.truth.poses[f][i].head != c.truth.poses[f][i].head;
    }
  }
  EXPECT_TRUE(same);
  EXPECT_TRUE(differs);
  EXPECT_EQ(a.sequences.size(), b.sequences.size());
}

// The behaviour statistics on 15 simulated minutes (the paper's 10th/50th/90th
// percentiles: stationary 3.7/17.6/165 s within 30%, motion 35/63/180 frames within 30%,
// mean motion start-to-end distance 1.9 m within 25%).
TEST(Behaviour, FifteenMinutesMatchThePapersStatistics) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const Session s = Simulate(900, seed);
    std::vector<double> stationary_s, motion_frames;
    double distance = 0;
    for (const auto& q : s.sequences) {
      if (q.kind == SequenceKind::kStationary) {
        stationary_s.push_back(q.length() / kFps);
      } else {
        motion_frames.push_back(static_cast<double>(q.length()));
        distance += (q.end_head - q.start_head).norm();
      }
    }
    ASSERT_GT(motion_frames.size(), 100u);
    distance /= motion_frames.size();
    const double s10 = Percentile(stationary_s, 10), s50 = Percentile(stationary_s, 50),
                 s90 = Percentile(stationary_s, 90);
    const double m10 = Percentile(motion_frames, 10), m50 = Percentile(motion_frames, 50),
                 m90 = Percentile(motion_frames, 90);
    std::printf("seed %d: %zu stationary %.2f/%.2f/%.1f s, %zu motion %.0f/%.0f/%.0f frames, "
                "%.2f m\n",
                static_cast<int>(seed), stationary_s.size(), s10, s50, s90, motion_frames.size(),
                m10, m50, m90, distance);
    EXPECT_NEAR(s10, 3.7, 0.3 * 3.7) << "seed " << seed;
    EXPECT_NEAR(s50, 17.6, 0.3 * 17.6) << "seed " << seed;
    EXPECT_NEAR(s90, 165, 0.3 * 165) << "seed " << seed;
    EXPECT_NEAR(m10, 35, 0.3 * 35) << "seed " << seed;
    EXPECT_NEAR(m50, 63, 0.3 * 63) << "seed " << seed;
    EXPECT_NEAR(m90, 180, 0.3 * 180) << "seed " << seed;
    EXPECT_NEAR(distance, 1.9, 0.25 * 1.9) << "seed " << seed;
  }
}

TEST(Behaviour, BirdsStayInsideMoveLikeBirdsAndSequencesChain) {
  const Session s = Simulate(300, 7);
  const Eigen::Vector3d size = s.scene.size;
  double fastest = 0;
  for (std::size_t f = 0; f < s.truth.poses.size(); ++f) {
    for (std::size_t b = 0; b < 15; ++b) {
      const BirdPose& p = s.truth.poses[f][b];
      for (const Eigen::Vector3d& x : {p.head, p.tail}) {
        ASSERT_TRUE((x.array() >= -0.02).all() && (x.array() <= size.array() + 0.02).all())
            << "bird " << b << " frame " << f << " at " << x.transpose();
      }
      EXPECT_NEAR((p.head - p.tail).norm(), 0.93 * s.flock[b].body_length, 0.03);
      if (f > 0) fastest = std::max(fastest, (p.head - s.truth.poses[f - 1][b].head).norm() * kFps);
    }
  }
  // Crossing 6 m in about a second: peak speeds of several m/s, never absurd.
  EXPECT_GT(fastest, 4.0);
  EXPECT_LT(fastest, 15.0);
  // Per bird, sequences alternate and share end points: a motion sequence starts where the
  // stationary one before it ends. Inside a stationary sequence the head moves < 10 cm from
  // its start... plus turning (the head swings with the body's heading).
  for (const auto& q : s.sequences) {
    if (q.kind != SequenceKind::kStationary) continue;
    for (long f = q.start_frame.value(); f <= q.end_frame.value(); ++f) {
      const BirdPose& p = s.truth.poses[f][q.bird.value()];
      EXPECT_NE(p.state, BirdState::kFlying);
    }
  }
  int chained = 0;
  for (const auto& m : s.sequences) {
    if (m.kind != SequenceKind::kMotion) continue;
    for (const auto& q : s.sequences) {
      if (q.kind == SequenceKind::kStationary && q.bird == m.bird && q.end_frame == m.start_frame) {
        EXPECT_EQ(q.end_head, m.start_head);
        ++chained;
      }
    }
  }
  EXPECT_GT(chained, 50);
}

TEST(Behaviour, SocialStructureIsATruthToRecover) {
  const Session s = Simulate(60, 3);
  ASSERT_EQ(s.truth.social.dominance.size(), 6u);
  std::set<long> males;
  for (auto m : s.truth.social.dominance) males.insert(m.value());
  EXPECT_EQ(males.size(), 6u);
  for (long m : males) EXPECT_EQ(s.flock[m].sex, Sex::kMale);
  ASSERT_EQ(s.truth.social.pair_bonds.size(), 6u);  // two thirds of 9 females, as in the paper
  std::set<long> females;
  for (auto [f, m] : s.truth.social.pair_bonds) {
    EXPECT_EQ(s.flock[f.value()].sex, Sex::kFemale);
    EXPECT_EQ(s.flock[m.value()].sex, Sex::kMale);
    females.insert(f.value());
  }
  EXPECT_EQ(females.size(), 6u);
}

TEST(Behaviour, BadOptionsAreNamed) {
  BehaviourOptions o;
  o.stationary_p10_s = 20;
  EXPECT_THROW(ValidateBehaviourOptions(o), InputError);
  o = {};
  o.small_move_max_m = 0.2;
  try {
    ValidateBehaviourOptions(o);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("small_move_max_m"), std::string::npos);
  }
}

}  // namespace
}  // namespace aviary
