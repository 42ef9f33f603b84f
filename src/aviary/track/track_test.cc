#include "aviary/track/track.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "aviary/track/oracle.h"
#include "aviary/track/tracklets.h"
#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

using testing::ErrorOf;
using Path = std::function<Eigen::Vector3d(int frame)>;  // nullopt-free: misses are listed apart

std::vector<CandidateFrame> Empty(int frames) {
  std::vector<CandidateFrame> out(frames);
  for (int f = 0; f < frames; ++f) out[f].frame = frame_t(f);
  return out;
}

void Add(std::vector<CandidateFrame>& frames, int f, const Eigen::Vector3d& x) {
  Candidate c;
  c.position_in_world = x;
  c.n_points = 20;
  c.extent = Eigen::Vector3d(0.1, 0.05, 0.05);
  frames[f].candidates.push_back(c);
}

// The track whose point at `frame` is nearest `x`, or nullptr.
const Track* TrackAt(const std::vector<Track>& tracks, int frame, const Eigen::Vector3d& x) {
  const Track* best = nullptr;
  double d = 1e9;
  for (const Track& t : tracks) {
    if (const TrackPoint* p = t.At(frame_t(frame)); p && (p->position - x).norm() < d) {
      d = (p->position - x).norm();
      best = &t;
    }
  }
  return best;
}

TEST(Tracker, TwoBirdsCrossingKeepTheirIdentities) {
  // Head-on at 2 m/s each, 3 cm apart in z at the crossing (frame 40): both predictions see
  // both candidates there, so LPT stops; re-tracking joins by velocity across the crossing.
  const Path a = [](int f) { return Eigen::Vector3d(1.0 + 2.0 * f / 40, 1.2, 1.5); };
  const Path b = [](int f) { return Eigen::Vector3d(5.0 - 2.0 * f / 40, 1.2, 1.53); };
  auto frames = Empty(80);
  for (int f = 0; f < 80; ++f) {
    Add(frames, f, a(f));
    Add(frames, f, b(f));
  }
  const auto tracks = TrackCandidates(frames, TrackerOptions{});
  ASSERT_EQ(tracks.size(), 2u);
  for (const Path& path : {a, b}) {
    const Track* t = TrackAt(tracks, 0, path(0));
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(t->first_frame(), frame_t(0));
    EXPECT_EQ(t->last_frame(), frame_t(79));
    for (const TrackPoint& p : t->points) {
      // 3 cm: the birds' separation at the crossing; a swap would be metres off.
      EXPECT_LT((p.position - path(p.frame.value())).norm(), 0.03) << p.frame;
    }
  }
}

TEST(Tracker, MissedFramesAreFilledAlongTheFlight) {
  const Path a = [](int f) {
    const double t = f / 40.0;
    return Eigen::Vector3d(1.0 + 2.0 * t, 1.0 + 0.5 * t, 1.5 + 0.3 * t);
  };
  auto frames = Empty(60);
  for (int f = 0; f < 60; ++f) {
    if (f >= 20 && f <= 23) continue;  // four missed detections
    Add(frames, f, a(f));
  }
  const auto tracks = TrackCandidates(frames, TrackerOptions{});
  ASSERT_EQ(tracks.size(), 1u);
  ASSERT_EQ(tracks[0].points.size(), 60u);
  for (const TrackPoint& p : tracks[0].points) {
    const bool missed = p.frame.value() >= 20 && p.frame.value() <= 23;
    EXPECT_EQ(p.filled, missed) << p.frame;
    EXPECT_EQ(p.n_points, missed ? 0 : 20);
    // Straight flight at constant speed: the fill and the smoothing are exact to rounding.
    EXPECT_LT((p.position - a(p.frame.value())).norm(), 1e-6) << p.frame;
    EXPECT_LT((p.velocity - Eigen::Vector3d(2.0, 0.5, 0.3)).norm(), 1e-4) << p.frame;
  }
}

TEST(Tracker, AGapLongerThanMaxGapSplitsTheTrack) {
  const Path a = [](int f) { return Eigen::Vector3d(1.0 + 1.0 * f / 40, 1.0, 1.5); };
  auto frames = Empty(70);
  for (int f = 0; f < 70; ++f) {
    if (f >= 20 && f < 42) continue;  // 22 missed frames > max_gap = 20
    Add(frames, f, a(f));
  }
  const auto tracks = TrackCandidates(frames, TrackerOptions{});
  ASSERT_EQ(tracks.size(), 2u);
  EXPECT_EQ(tracks[0].last_frame(), frame_t(19));
  EXPECT_EQ(tracks[1].first_frame(), frame_t(42));
  EXPECT_EQ(tracks[0].id, track_t(0));  // ids in start order
  EXPECT_EQ(tracks[1].id, track_t(1));
}

TEST(TrackletLinker, AmbiguityStopsTheTrackletConservatively) {
  TrackerOptions options;
  track_internal::TrackletLinker linker(options);
  const auto cand = [](double x, double y) {
    Candidate c;
    c.position_in_world = {x, y, 1.5};
    return c;
  };
  for (int f = 0; f < 10; ++f) {
    EXPECT_TRUE(linker.Push(frame_t(f), {cand(1.0 + 0.025 * f, 1.0)}).empty()) << f;
  }
  ASSERT_EQ(linker.active().size(), 1u);
  // Two candidates 3 cm either side of the prediction (1.25, 1.0): the tracklet ends.
  auto ended = linker.Push(frame_t(10), {cand(1.25, 0.97), cand(1.25, 1.03)});
  ASSERT_EQ(ended.size(), 1u);
  EXPECT_EQ(ended[0].points.size(), 10u);
  EXPECT_EQ(linker.active().size(), 2u);  // each candidate starts a new tracklet

  // One candidate wanted by two tracklets: both end, the candidate starts a third.
  track_internal::TrackletLinker merge(options);
  for (int f = 0; f < 5; ++f) {
    merge.Push(frame_t(f), {cand(1.0 + 0.02 * f, 1.0), cand(1.0 + 0.02 * f, 1.16)});
  }
  ASSERT_EQ(merge.active().size(), 2u);
  ended = merge.Push(frame_t(5), {cand(1.1, 1.08)});
  EXPECT_EQ(ended.size(), 2u);
  ASSERT_EQ(merge.active().size(), 1u);
  EXPECT_EQ(merge.active()[0].points.size(), 1u);
}

// What the WILD protocol reads at a sequence's first frame: tracks there. Bird A is seen at
// frame 0, missed on frames 1-2 (its one-point tracklet is dropped), seen again from frame 3;
// bird B is first seen at frame 4; bird C flies in view at frame 30; a ghost flickers at
// frames 2..9 (8 frames). With extend_start (default 20) A and B start at frame 0 -- A
// through its frame-0 candidate, B held at its first position -- C still starts at 30, and
// the ghost stays dropped (the frames the extension adds do not count).
TEST(Tracker, TracksSeenJustAfterTheFirstFrameAreFollowedBackToIt) {
  const Eigen::Vector3d a(2.0, 1.0, 1.0), b(4.0, 1.5, 0.5), ghost(1.0, 2.0, 2.0);
  const Path c = [](int f) { return Eigen::Vector3d(3.0 + 1.0 * (f - 30) / 40, 0.5, 1.5); };
  const auto scene = [&] {
    auto frames = Empty(60);
    for (int f = 0; f < 60; ++f) {
      if (f == 0 || f >= 3) Add(frames, f, a + Eigen::Vector3d(0.01 * (f % 3), 0, 0));
      if (f >= 4) Add(frames, f, b);
      if (f >= 30) Add(frames, f, c(f));
      if (f >= 2 && f <= 9) Add(frames, f, ghost);
    }
    return frames;
  };
  const auto frames = scene();
  TrackerOptions off;
  off.extend_start = 0;
  const auto before = TrackCandidates(frames, off);
  ASSERT_EQ(before.size(), 3u);
  EXPECT_EQ(TrackAt(before, 10, a)->first_frame(), frame_t(3));
  EXPECT_EQ(TrackAt(before, 10, b)->first_frame(), frame_t(4));

  const auto tracks = TrackCandidates(frames, TrackerOptions{});
  ASSERT_EQ(tracks.size(), 3u);  // A, B, C; no ghost
  const Track* ta = TrackAt(tracks, 10, a);
  const Track* tb = TrackAt(tracks, 10, b);
  const Track* tc = TrackAt(tracks, 40, c(40));
  ASSERT_TRUE(ta && tb && tc);
  EXPECT_EQ(ta->first_frame(), frame_t(0));
  EXPECT_FALSE(ta->points[0].filled);  // its own frame-0 candidate
  EXPECT_LT((ta->points[0].position - a).norm(), 1e-9);
  EXPECT_TRUE(ta->points[1].filled && ta->points[2].filled);
  EXPECT_LT((ta->points[1].position - a).norm(), 0.02);  // between a and the start node
  EXPECT_EQ(tb->first_frame(), frame_t(0));
  for (int f = 0; f < 4; ++f) {
    EXPECT_TRUE(tb->points[f].filled);
    EXPECT_LT((tb->points[f].position - b).norm(), 1e-6) << f;
    EXPECT_EQ(tb->points[f].velocity, Eigen::Vector3d::Zero()) << f;  // held: at rest
  }
  EXPECT_FALSE(tb->points[4].filled);
  EXPECT_EQ(tc->first_frame(), frame_t(30));  // beyond extend_start: not extended
  // Ids still in start order, and streaming equals batch (TrackCandidates takes finished
  // tracks every frame; here only every 7th frame and at the end).
  for (std::size_t i = 0; i < tracks.size(); ++i) EXPECT_EQ(tracks[i].id, track_t(i));
  EXPECT_LT((tracks[0].points[0].position - a).norm(), (tracks[1].points[0].position - a).norm());
  Tracker tracker{TrackerOptions{}};
  std::vector<Track> streamed;
  for (const auto& f : frames) {
    tracker.Push(f);
    if (f.frame.value() % 7 != 3) continue;
    for (auto& t : tracker.TakeFinished()) streamed.push_back(std::move(t));
  }
  for (auto& t : tracker.Finish()) streamed.push_back(std::move(t));
  std::sort(streamed.begin(), streamed.end(),
            [](const Track& x, const Track& y) { return x.id < y.id; });
  EXPECT_EQ(streamed, tracks);
}

TEST(Tracker, SpuriousCandidatesMakeNoTrack) {
  const Path a = [](int f) { return Eigen::Vector3d(2.0 + 0.5 * f / 40, 1.0, 2.0); };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto frames = Empty(100);
  for (int f = 0; f < 100; ++f) {
    Add(frames, f, a(f));
    // A ghost now and then, anywhere in the aviary, never twice in a row.
    if (f % 3 == 0) Add(frames, f, Eigen::Vector3d(6 * u(rng), 2.4 * u(rng), 2.4 * u(rng)));
  }
  const auto tracks = TrackCandidates(frames, TrackerOptions{});
  ASSERT_EQ(tracks.size(), 1u);
  EXPECT_EQ(tracks[0].points.size(), 100u);
  for (const TrackPoint& p : tracks[0].points) {
    EXPECT_LT((p.position - a(p.frame.value())).norm(), 1e-6);
  }
}

// Two birds 12 cm apart (beyond link_distance, so LPT keeps them apart), both unseen on
// frames 30-32 while changing speed unevenly. Costs (speed change / 2 m/s + projection
// distance / 0.2 m gate at gap 3): bird 1's end to bird 2's start 0.05 + 0.60 = 0.65, to its
// own start 0.20 + 0.50 = 0.70; bird 2's end to bird 2's start 0.80 + 0.43 = 1.23, to bird
// 1's start not allowed (2.1 m/s speed change). Greedy, taking bird 1's end's best start
// first, joins it to bird 2 and leaves bird 2's end alone (0.65 + 2 for an end left alone);
// the global assignment joins both right (0.70 + 1.23).
TEST(Tracker, RetrackingUsesTheGlobalAssignmentWhereGreedyFails) {
  const auto bird = [](double x29, double v_before, double x33, double v_after, double y) {
    return [=](int f) {
      const double x = f <= 29 ? x29 + v_before * (f - 29) / 40 : x33 + v_after * (f - 33) / 40;
      return Eigen::Vector3d(x, y, 1.5);
    };
  };
  const Path one = bird(2.0, 1.0, 1.98, 0.6, 1.0), two = bird(2.0, 2.7, 2.105, 1.1, 1.12);
  auto frames = Empty(60);
  for (int f = 0; f < 60; ++f) {
    if (f >= 30 && f <= 32) continue;
    Add(frames, f, one(f));
    Add(frames, f, two(f));
  }
  TrackerOptions options;
  const auto end_of = [](const Path& p, int f, double v) {
    return track_internal::TrackletEnd{f, p(f), Eigen::Vector3d(v, 0, 0)};
  };
  const auto cost = [&](const Path& a, double va, const Path& b, double vb) {
    return track_internal::JoinCost(end_of(a, 29, va), end_of(b, 33, vb), options);
  };
  ASSERT_TRUE(cost(one, 1.0, two, 1.1) && cost(one, 1.0, one, 0.6) && cost(two, 2.7, two, 1.1));
  EXPECT_FALSE(cost(two, 2.7, one, 0.6));
  EXPECT_LT(*cost(one, 1.0, two, 1.1), *cost(one, 1.0, one, 0.6));  // greedy's wrong pick
  const auto tracks = TrackCandidates(frames, options);
  ASSERT_EQ(tracks.size(), 2u);
  for (const Path& path : {one, two}) {
    const Track* t = TrackAt(tracks, 10, path(10));
    ASSERT_NE(t, nullptr);
    ASSERT_NE(t->At(frame_t(50)), nullptr);
    EXPECT_LT((t->At(frame_t(50))->position - path(50)).norm(), 1e-6);
    EXPECT_TRUE(t->At(frame_t(31))->filled);
  }
}

// Birds that fly and perch, breaking tracklets now and then: a long input.
std::vector<CandidateFrame> LongScene(int frames, int birds, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto out = Empty(frames);
  for (int b = 0; b < birds; ++b) {
    const double phase = u(rng) * 6.28, speed = 0.5 + u(rng);
    for (int f = 0; f < frames; ++f) {
      if (u(rng) < 0.05) continue;  // misses
      const double t = f / 40.0 * speed + phase;
      Add(out, f,
          Eigen::Vector3d(3 + 2.5 * std::sin(t), 0.4 + 0.5 * b + 0.1 * std::cos(2 * t),
                          1.2 + 0.8 * std::cos(t)) +
              Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    }
    for (int f = 0; f < frames; f += 37) {
      Add(out, f, Eigen::Vector3d(6 * u(rng), 2.4 * u(rng), 2.4 * u(rng)));  // ghosts
    }
  }
  return out;
}

TEST(Tracker, StreamingEqualsBatchWithBoundedMemoryAndIsDeterministic) {
  const auto frames = LongScene(6000, 4, 3);
  TrackerOptions options;
  const auto batch = TrackCandidates(frames, options);
  EXPECT_EQ(TrackCandidates(frames, options), batch);  // run twice: the same
  Tracker tracker(options);
  std::vector<Track> streamed;
  std::size_t most_held = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    tracker.Push(frames[i]);
    most_held = std::max(most_held, tracker.held_tracklets());
    if (i % 97 == 0) {
      for (auto& t : tracker.TakeFinished()) streamed.push_back(std::move(t));
    }
  }
  for (auto& t : tracker.Finish()) streamed.push_back(std::move(t));
  std::sort(streamed.begin(), streamed.end(),
            [](const Track& a, const Track& b) { return a.id < b.id; });
  EXPECT_EQ(streamed, batch);
  // 4 birds over 6000 frames: the held tracklets stay a handful, not growing with the input
  // (measured: at most 20; the bound of 60 is 15 a bird, far below the tracklets made).
  EXPECT_LT(most_held, 60u);
  ASSERT_GE(batch.size(), 4u);
  for (std::size_t i = 0; i < batch.size(); ++i) EXPECT_EQ(batch[i].id, track_t(i));
}

// 40 birds circling in a 1.2 m box: ambiguities chain so that join components stay open;
// the decision horizon must keep memory bounded, and streaming must still equal batch.
TEST(Tracker, ADenseFlockStaysBoundedAndStreamingStillEqualsBatch) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.01);
  auto frames = Empty(1500);
  for (int b = 0; b < 40; ++b) {
    const double w = 1 + 2 * u(rng), p = 6.28 * u(rng), q = 6.28 * u(rng);
    for (int f = 0; f < 1500; ++f) {
      if (u(rng) < 0.05) continue;
      const double t = f / 40.0;
      Add(frames, f,
          Eigen::Vector3d(2 + 0.6 * std::sin(w * t + p), 1 + 0.6 * std::cos(0.7 * w * t + q),
                          1 + 0.6 * std::sin(0.5 * w * t + p + q)) +
              Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    }
  }
  TrackerOptions options;
  const auto batch = TrackCandidates(frames, options);
  Tracker tracker(options);
  std::vector<Track> streamed;
  std::size_t most_held = 0;
  for (const auto& f : frames) {
    tracker.Push(f);
    most_held = std::max(most_held, tracker.held_tracklets());
    for (auto& t : tracker.TakeFinished()) streamed.push_back(std::move(t));
  }
  for (auto& t : tracker.Finish()) streamed.push_back(std::move(t));
  std::sort(streamed.begin(), streamed.end(),
            [](const Track& a, const Track& b) { return a.id < b.id; });
  EXPECT_EQ(streamed, batch);
  // Bounded by the birds and the horizon, not by the 1500 frames: measured at most 356
  // tracklet records (about 9 a bird); 600 leaves room for a different tuning.
  EXPECT_LT(most_held, 600u);
  RecordProperty("most_held", static_cast<int>(most_held));
}

TEST(Tracker, TracksOfWeakPointsAreRecognisedByTheirShare) {
  // Two perched birds 1 m apart: one made of strong points, one of candidates 80% weak.
  auto frames = Empty(40);
  for (int f = 0; f < 40; ++f) {
    Add(frames, f, Eigen::Vector3d(1, 1, 1));
    Add(frames, f, Eigen::Vector3d(2, 1, 1));
    frames[f].candidates.back().weak_points = 16;
  }
  const auto tracks = TrackCandidates(frames, TrackerOptions{});
  ASSERT_EQ(tracks.size(), 2u);
  const Track* strong = TrackAt(tracks, 20, Eigen::Vector3d(1, 1, 1));
  const Track* weak = TrackAt(tracks, 20, Eigen::Vector3d(2, 1, 1));
  ASSERT_TRUE(strong && weak && strong != weak);
  EXPECT_EQ(weak->At(frame_t(20))->weak_points, 16);
  EXPECT_FALSE(IsWeakTrack(*strong, 0.5));
  EXPECT_TRUE(IsWeakTrack(*weak, 0.5));
  EXPECT_TRUE(IsWeakTrack(*weak, 0.79));
  EXPECT_FALSE(IsWeakTrack(*weak, 0.8));  // exactly 80%: not more than the share
  EXPECT_FALSE(IsWeakTrack(*weak, 1.0));  // 1: off
  EXPECT_TRUE(IsWeakTrack(*weak, 0.0) && !IsWeakTrack(*strong, 0.0));
}

TEST(Tracker, BadInputIsRefusedClearly) {
  TrackerOptions o;
  o.link_distance = -0.1;
  EXPECT_NE(ErrorOf([&] { o.Check(); }).find("--link-distance"), std::string::npos);
  o = {};
  o.fps = std::nan("");
  EXPECT_NE(ErrorOf([&] { Tracker t(o); }).find("--fps"), std::string::npos);
  o = {};
  o.max_gap = -1;
  EXPECT_NE(ErrorOf([&] { o.Check(); }).find("--max-gap"), std::string::npos);
  o = {};
  o.extend_start = -2;
  EXPECT_NE(ErrorOf([&] { o.Check(); }).find("--extend-start"), std::string::npos);
  o = {};
  o.max_weak_share = 1.5;
  EXPECT_NE(ErrorOf([&] { o.Check(); }).find("--max-weak-share must be in [0, 1] (got 1.5)"),
            std::string::npos);
  Tracker tracker{TrackerOptions{}};
  auto frames = Empty(3);
  tracker.Push(frames[2]);
  EXPECT_NE(ErrorOf([&] { tracker.Push(frames[1]); }).find("increasing order"), std::string::npos);
  Add(frames, 0, Eigen::Vector3d(1, std::nan(""), 1));
  Tracker other{TrackerOptions{}};
  EXPECT_NE(ErrorOf([&] { other.Push(frames[0]); }).find("not finite"), std::string::npos);
}

TEST(OracleForest, KeepsEveryBranchOfAnAmbiguity) {
  // A bird tracked for 30 frames, then two candidates 6 cm apart, drifting apart at
  // 0.4 m/s: LPT stops; both branches pass the join gates; the tracker picks one, the
  // oracle keeps both.
  const Path a = [](int f) { return Eigen::Vector3d(1.0 + 1.0 * f / 40, 1.0, 1.5); };
  auto frames = Empty(60);
  for (int f = 0; f < 60; ++f) {
    if (f < 30) {
      Add(frames, f, a(f));
    } else {
      const double s = 0.03 + 0.2 * (f - 30) / 40;
      Add(frames, f, a(f) + Eigen::Vector3d(0, s, 0));
      Add(frames, f, a(f) - Eigen::Vector3d(0, s, 0));
    }
  }
  const OracleForest forest = OracleForest::Build(frames, TrackerOptions{});
  const auto leaves = forest.Leaves(frame_t(5), a(5), frame_t(59));
  ASSERT_EQ(leaves.size(), 2u);
  const double s59 = 0.03 + 0.2 * 29 / 40.0;
  std::vector<double> ys = {leaves[0].y(), leaves[1].y()};
  std::sort(ys.begin(), ys.end());
  EXPECT_NEAR(ys[0], 1.0 - s59, 1e-6);
  EXPECT_NEAR(ys[1], 1.0 + s59, 1e-6);
  // Before the split there is one leaf, the bird itself.
  const auto early = forest.Leaves(frame_t(5), a(5), frame_t(20));
  ASSERT_EQ(early.size(), 1u);
  EXPECT_LT((early[0] - a(20)).norm(), 1e-6);
  EXPECT_TRUE(forest.Leaves(frame_t(5), a(5), frame_t(4)).empty());

  const auto tracks = TrackCandidates(frames, TrackerOptions{});
  const auto end = WildEndPoint(tracks, frame_t(5), a(5), frame_t(59));
  ASSERT_TRUE(end.has_value());
  EXPECT_NEAR(std::abs(end->y() - 1.0), s59, 1e-6);  // one of the two branches
}

}  // namespace
}  // namespace aviary
