#include "aviary/social/social.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "aviary/util/error.h"

namespace aviary {
namespace {

using ::testing::HasSubstr;

constexpr double kFps = 10;  // 0.1 s per frame keeps the hand arithmetic simple

// Birds 0, 1 male; 2, 3 female.
SocialInput Base() {
  SocialInput in;
  in.fps = kFps;
  in.birds = {{bird_t(0), "M0", Sex::kMale},
              {bird_t(1), "M1", Sex::kMale},
              {bird_t(2), "F2", Sex::kFemale},
              {bird_t(3), "F3", Sex::kFemale}};
  return in;
}

void Perch(SocialInput& in, long bird, long start, long end, Eigen::Vector3d at,
           Eigen::Vector3d end_at = Eigen::Vector3d::Constant(NAN)) {
  StationaryPeriod p;
  p.bird = bird_t(bird);
  p.start = frame_t(start);
  p.end = frame_t(end);
  p.start_position = at;
  p.end_position = end_at.allFinite() ? end_at : at;
  p.source = fmt::format("row{}", in.periods.size() + 1);
  in.periods.push_back(p);
}

std::vector<std::string> Describe(const InteractionSet& set) {
  std::vector<std::string> out;
  for (const auto& e : set.events) {
    out.push_back(fmt::format("{} {} {} {}", e.frame.value(), e.actor.value(), ToString(e.type),
                              e.target.value()));
  }
  return out;
}

TEST(SocialInteractions, ApproachStayLeaveAtExactlyTheDistance) {
  SocialInput in = Base();
  Perch(in, 2, 0, 100, {0, 0, 2});
  Perch(in, 0, 20, 60, {0.5, 0, 2});  // lands exactly 0.5 m away: an approach (inclusive)
  Perch(in, 1, 30, 40, {0.5000001, 0, 2.0}, {0.5000001, 0, 2.0});
  in.periods.back().start_position.x() = 0.50001;  // 0.50001 m: just out of range of bird 2
  in.periods.back().end_position.x() = 0.50001;
  const auto set = DetectInteractions(in, SocialOptions{});
  // Bird 0 lands at frame 20 beside bird 2 (0.5 m); bird 2 stays > 1 s -> "2 stays with 0"
  // at 20 + 10 frames; bird 1 lands 1e-5 m beside bird 0 and leaves it at frame 40; bird 0
  // leaves bird 2 at frame 60.
  EXPECT_THAT(Describe(set), ::testing::ElementsAre("20 0 approach 2", "30 1 approach 0",
                                                    "30 2 stay 0", "40 0 stay 1", "40 1 leave 0",
                                                    "60 0 leave 2"));
}

TEST(SocialInteractions, StayNeedsStrictlyMoreThanTheWindowAndDisplacementsAreWins) {
  SocialInput in = Base();
  Perch(in, 1, 0, 30, {0, 0, 2});     // approached at frame 20, leaves at 30: exactly 1 s
  Perch(in, 0, 20, 100, {0.2, 0, 2});
  Perch(in, 3, 0, 31, {3, 0, 2});     // approached at 20, leaves at 31: 1.1 s -> stays
  Perch(in, 2, 20, 100, {3.2, 0, 2});
  const auto set = DetectInteractions(in, SocialOptions{});
  bool stay_1 = false, stay_3 = false;
  for (const auto& e : set.events) {
    if (e.type != InteractionType::kStay) continue;
    stay_1 |= e.actor == bird_t(1);
    stay_3 |= e.actor == bird_t(3);
  }
  EXPECT_FALSE(stay_1);  // left at exactly 1 s: within the window
  EXPECT_TRUE(stay_3);
  ASSERT_EQ(set.displacements.size(), 1u);
  EXPECT_EQ(set.displacements[0].winner, bird_t(0));
  EXPECT_EQ(set.displacements[0].loser, bird_t(1));
}

TEST(SocialInteractions, ApproachedByTwoBirdsAtOnce) {
  SocialInput in = Base();
  in.last_frame = 100;  // the periods ending there are cut by the recording: no leaves
  Perch(in, 2, 0, 100, {1, 1, 2});
  Perch(in, 0, 50, 100, {1.3, 1, 2});
  Perch(in, 1, 50, 100, {0.7, 1, 2});
  const auto set = DetectInteractions(in, SocialOptions{});
  // Both approach 2 (neither approaches the other: they land at the same instant), and 2
  // stays with each.
  EXPECT_THAT(Describe(set), ::testing::ElementsAre("50 0 approach 2", "50 1 approach 2",
                                                    "60 2 stay 0", "60 2 stay 1"));
  // Without the recording's end, the three take off together at frame 100 and each leaves
  // the others.
  in.last_frame = -1;
  EXPECT_EQ(DetectInteractions(in, SocialOptions{}).events.size(), 8u);
}

TEST(SocialInteractions, ThePeriodsCutByTheRecordingGiveNoApproachOrStay) {
  SocialInput in = Base();
  in.first_frame = 0;
  in.last_frame = 105;
  Perch(in, 2, 0, 105, {0, 0, 2});
  Perch(in, 0, 0, 50, {0.2, 0, 2});   // already there at the start: no approach
  Perch(in, 1, 100, 105, {0.3, 0, 2});  // lands at 100; the end at 105 is before 1 s passes
  const auto set = DetectInteractions(in, SocialOptions{});
  EXPECT_THAT(Describe(set), ::testing::ElementsAre("50 0 leave 2", "100 1 approach 2"));
  EXPECT_TRUE(set.displacements.empty());
}

TEST(SocialPairBonds, SongsNobodyInRangeAndAFemaleWithoutSongs) {
  SocialInput in = Base();
  Perch(in, 0, 0, 1000, {0, 0, 2});
  Perch(in, 2, 0, 1000, {0.3, 0, 2});
  Perch(in, 1, 0, 1000, {5, 0, 2});
  Perch(in, 3, 0, 1000, {2.5, 0, 2});  // nobody within 0.5 m: no songs for her
  for (long f : {100, 200, 300}) in.songs.push_back({bird_t(0), frame_t(f), "song"});
  in.songs.push_back({bird_t(1), frame_t(400), "song"});  // nobody in range of bird 1
  const auto set = DetectInteractions(in, SocialOptions{});
  long songs = 0;
  for (const auto& e : set.events) songs += e.type == InteractionType::kSong;
  EXPECT_EQ(songs, 3);
  const auto bonds = FindPairBonds(in, set, SocialOptions{});
  ASSERT_EQ(bonds.size(), 1u);
  EXPECT_EQ(bonds[0].female, bird_t(2));
  EXPECT_EQ(bonds[0].male, bird_t(0));
  EXPECT_DOUBLE_EQ(bonds[0].share, 1.0);
  EXPECT_EQ(bonds[0].songs, 3);
}

TEST(SocialPairBonds, ExactlyHalfIsNoBondAndOneStraySongIsNone) {
  SocialInput in = Base();
  Perch(in, 2, 0, 1000, {1, 0, 2});
  Perch(in, 0, 0, 1000, {1.3, 0, 2});
  Perch(in, 1, 0, 1000, {0.7, 0, 2});
  in.songs = {{bird_t(0), frame_t(10), "a"}, {bird_t(1), frame_t(50), "b"}};
  SocialOptions o;
  o.min_bond_songs = 1;  // the paper's rule alone
  EXPECT_TRUE(FindPairBonds(in, DetectInteractions(in, o), o).empty());  // 50% is not > 50%
  in.songs.push_back({bird_t(0), frame_t(90), "c"});
  auto bonds = FindPairBonds(in, DetectInteractions(in, o), o);
  ASSERT_EQ(bonds.size(), 1u);
  EXPECT_NEAR(bonds[0].share, 2.0 / 3.0, 1e-12);
  // With the default minimum of 3 songs, 2 songs from him are not yet a bond; 3 are.
  o.min_bond_songs = 3;
  EXPECT_TRUE(FindPairBonds(in, DetectInteractions(in, o), o).empty());
  in.songs.push_back({bird_t(0), frame_t(95), "d"});
  bonds = FindPairBonds(in, DetectInteractions(in, o), o);
  ASSERT_EQ(bonds.size(), 1u);
  EXPECT_EQ(bonds[0].songs, 3);
  EXPECT_EQ(bonds[0].total, 4);
}

TEST(SocialDominance, DavidsScoreByHand) {
  // 0 beats 1 twice, 1 beats 2 once, 2 beats 0 never, 0 beats 2 once.
  Eigen::MatrixXd wins = Eigen::MatrixXd::Zero(3, 3);
  wins(0, 1) = 2;
  wins(1, 2) = 1;
  wins(0, 2) = 1;
  // P = [[0,1,1],[0,0,1],[0,0,0]]; w = (2,1,0), l = (0,1,2); w2 = P w = (1,0,0);
  // l2 = P^T l = (0,0,1); DS = w + w2 - l - l2 = (3, 0, -3).
  const Eigen::VectorXd ds = DavidsScores(wins);
  EXPECT_NEAR(ds(0), 3, 1e-12);
  EXPECT_NEAR(ds(1), 0, 1e-12);
  EXPECT_NEAR(ds(2), -3, 1e-12);
}

TEST(SocialDominance, EloAndRanksFromDisplacements) {
  SocialInput in = Base();
  Perch(in, 1, 0, 25, {0, 0, 2});
  Perch(in, 0, 20, 100, {0.2, 0, 2});  // 0 displaces 1 at frame 25
  const auto set = DetectInteractions(in, SocialOptions{});
  const auto rows = Dominance(in, set, SocialOptions{});
  ASSERT_EQ(rows.size(), 4u);
  // One win from equal ratings: expected 0.5, so +-k/2 = 50.
  EXPECT_EQ(rows[0].bird, bird_t(0));
  EXPECT_NEAR(rows[0].elo, 1050, 1e-9);
  EXPECT_NEAR(rows[1].elo, 950, 1e-9);
  EXPECT_EQ(rows[0].rank_davids, 1);
  EXPECT_EQ(rows[0].rank_elo, 1);
  EXPECT_EQ(rows[1].rank_elo, 4);
}

TEST(SocialEthogram, TransitionsOfAPairWithinTheGap) {
  SocialInput in = Base();
  Perch(in, 2, 0, 1000, {0, 0, 2});
  Perch(in, 0, 100, 400, {0.3, 0, 2});  // approach 100, female stays 110, male leaves 400
  in.songs = {{bird_t(0), frame_t(200), "s"}};
  SocialOptions o;
  const auto set = DetectInteractions(in, o);
  const std::vector<PairBond> bonds = {{bird_t(2), bird_t(0), 1.0, 1, 1}};
  const Ethograms e = TransitionEthograms(in, set, bonds, o);
  // male_approaches -> female_stays -> male_sings -> male_leaves: three transitions, all
  // within 60 s (the song 9 s after the stay, the leave 20 s after the song).
  EXPECT_EQ(e.bonded.counts.sum(), 3);
  EXPECT_EQ(e.nonbonded.counts.sum(), 0);
  EXPECT_EQ(e.bonded.counts(0, 7), 1);  // male_approaches -> female_stays
  EXPECT_EQ(e.bonded.counts(7, 4), 1);  // female_stays -> male_sings
  EXPECT_EQ(e.bonded.counts(4, 2), 1);  // male_sings -> male_leaves
  EXPECT_DOUBLE_EQ(e.bonded.probability()(0, 7), 1.0);
  o.transition_max_gap_s = 15;  // the leave (20 s after the song) is no longer a transition
  EXPECT_EQ(TransitionEthograms(in, set, bonds, o).bonded.counts.sum(), 2);
}

TEST(SocialAssociation, SimpleRatioIndexByHand) {
  SocialInput in = Base();
  // Birds 0 and 2 together (0.3 m) for frames 0-99 (10 s, 11 samples at 1 s from t=0..10);
  // bird 2 alone after that until frame 199 (t = 11..19: 9 more samples with only 2 seen).
  Perch(in, 0, 0, 100, {0, 0, 2});
  Perch(in, 2, 0, 199, {0.3, 0, 2});
  const Association a = AssociationNetwork(in, SocialOptions{});
  const int i0 = a.order.index_of[0], i2 = a.order.index_of[2];
  // Samples t = 0..19: together t = 0..10 (11), 2 alone t = 11..19 (9): SRI = 11 / 20.
  EXPECT_NEAR(a.sri(i0, i2), 11.0 / 20.0, 1e-12);
  EXPECT_NEAR(a.strength(i0), 11.0 / 20.0, 1e-12);
  EXPECT_NEAR(a.eigenvector(i0), 1.0, 1e-9);
}

TEST(SocialInput, BadRowsAreNamed) {
  auto error_of = [](const SocialInput& in) {
    try {
      ValidateSocialInput(in);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  SocialInput in = Base();
  in.songs.push_back({bird_t(9), frame_t(3), "songs.csv:7"});
  EXPECT_THAT(error_of(in), HasSubstr("songs.csv:7: bird_id 9 is not in the list"));
  in = Base();
  Perch(in, 0, 50, 40, {0, 0, 0});
  EXPECT_THAT(error_of(in), HasSubstr("row1: stationary period of bird 0 ends (frame 40) before"));
  in = Base();
  Perch(in, 1, 0, 50, {0, 0, 0});
  Perch(in, 1, 40, 60, {0, 0, 0});
  EXPECT_THAT(error_of(in), HasSubstr("row2: stationary period of bird 1 (frames 40-60) overlaps"));
  in = Base();
  Perch(in, 1, 0, 50, {0, 0, 0});
  Perch(in, 1, 50, 60, {0, 0, 0});  // sharing the boundary frame is allowed
  EXPECT_EQ(error_of(in), "(no error)");
}

}  // namespace
}  // namespace aviary
