#include "aviary/track/departures.h"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <tuple>

#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

const Eigen::Vector3d kPerch(2.0, 1.0, 2.0);

// A track over frames [first, last] at position(frame).
template <typename F>
Track MakeTrack(long id, long first, long last, F position) {
  Track t;
  t.id = track_t(id);
  for (long f = first; f <= last; ++f) {
    TrackPoint p;
    p.frame = frame_t(f);
    p.position = position(f);
    t.points.push_back(p);
  }
  return t;
}

// Flies off along x at 2.4 m/s (6 cm a frame) from the perch, starting at frame `from`.
Eigen::Vector3d Flight(long f, long from) {
  return kPerch + Eigen::Vector3d(2.4 * double(f - from) / 40, 0, 0);
}

const Track* AtFrame(const std::vector<Track>& tracks, long frame, const Eigen::Vector3d& x) {
  const Track* best = nullptr;
  double d = 1e9;
  for (const Track& t : tracks) {
    const TrackPoint* p = t.At(frame_t(frame));
    if (p != nullptr && (p->position - x).norm() < d) d = (p->position - x).norm(), best = &t;
  }
  return best;
}

TEST(SpliceDepartures, TheBirdIsTheTrackThatFliesNotTheOneThatStaysAndFades) {
  // A: perched from 0, its candidate stays on the empty perch after the take-off at 50 and
  // fades at 90 (a reused CNN mask). B: the flight, from 50 to 120.
  std::vector<Track> tracks = {
      MakeTrack(0, 0, 90, [](long) -> Eigen::Vector3d { return kPerch; }),
      MakeTrack(1, 50, 120, [](long f) -> Eigen::Vector3d { return Flight(f, 50); })};
  const auto out = SpliceDepartures(tracks, 10, DepartureOptions{});
  ASSERT_EQ(out.size(), 2u);
  const Track* bird = AtFrame(out, 0, kPerch);
  ASSERT_NE(bird, nullptr);
  EXPECT_EQ(bird->first_frame(), frame_t(0));
  EXPECT_EQ(bird->last_frame(), frame_t(120));
  EXPECT_NEAR((bird->points.back().position - Flight(120, 50)).norm(), 0, 1e-12);
  // The ghost: A from where the bird is over 0.2 m away (frame 54: 0.24 m).
  const Track& ghost = out[0].first_frame() == frame_t(0) ? out[1] : out[0];
  EXPECT_EQ(ghost.first_frame(), frame_t(54));
  EXPECT_EQ(ghost.last_frame(), frame_t(90));
  EXPECT_EQ(out[0].id, track_t(0));  // renumbered in the tracker's order
  EXPECT_EQ(out[1].id, track_t(1));
  EXPECT_EQ(out[0].first_frame(), frame_t(0));

  // Off: as given.
  DepartureOptions off;
  off.radius = 0;
  EXPECT_EQ(SpliceDepartures(tracks, 10, off), tracks);
}

TEST(SpliceDepartures, BothFollowedBackToTheFirstFrameTheFlightWins) {
  // The WILD case: the start rule followed the flight back to the sequence's first frame on
  // the perch's own candidates, so two tracks sit on the perch there. After the splice only
  // the flight does; the ghost begins once the two are apart.
  std::vector<Track> tracks = {MakeTrack(0, 0, 60, [](long) -> Eigen::Vector3d { return kPerch; }),
                               MakeTrack(1, 0, 70, [](long f) -> Eigen::Vector3d {
                                 return f < 10 ? kPerch : Flight(f, 10);
                               })};
  const auto out = SpliceDepartures(tracks, 10, DepartureOptions{});
  ASSERT_EQ(out.size(), 2u);
  int at_start = 0;
  for (const Track& t : out) at_start += t.At(frame_t(0)) != nullptr;
  EXPECT_EQ(at_start, 1);
  const Track* bird = AtFrame(out, 0, kPerch);
  ASSERT_NE(bird, nullptr);
  EXPECT_EQ(bird->last_frame(), frame_t(70));
  EXPECT_GT((bird->points.back().position - kPerch).norm(), 1.0);
}

TEST(SpliceDepartures, TwoGhostsOnThePerchBothLoseTheStart) {
  // Three tracks followed back to the first frame on one perch: the flight and two that stay
  // (the bird's cloud split in two, or the revealed background and a reused mask). Before,
  // only one of the two was cut and the other, nearer the perch, was the WILD hypothesis.
  std::vector<Track> tracks = {
      MakeTrack(0, 0, 60, [](long) -> Eigen::Vector3d { return kPerch; }),
      MakeTrack(1, 0, 55,
                [](long) -> Eigen::Vector3d { return kPerch + Eigen::Vector3d(0, 0.01, 0); }),
      MakeTrack(2, 0, 70, [](long f) -> Eigen::Vector3d {
        return (f < 10 ? kPerch : Flight(f, 10)) + Eigen::Vector3d(0, 0, 0.03);
      })};
  const auto out = SpliceDepartures(tracks, 10, DepartureOptions{});
  ASSERT_EQ(out.size(), 3u);
  int at_start = 0;
  for (const Track& t : out) at_start += t.At(frame_t(0)) != nullptr;
  EXPECT_EQ(at_start, 1);  // only the bird
  const Track* bird = AtFrame(out, 0, kPerch);
  ASSERT_NE(bird, nullptr);
  EXPECT_EQ(bird->last_frame(), frame_t(70));
  for (const Track& t : out) {
    if (&t != bird) {
      EXPECT_EQ(t.first_frame(), frame_t(14)) << t.id.value();  // 0.24 m apart
    }
  }
}

TEST(SpliceDepartures, ABirdThatLandsAndTakesOffAgainIsOneTrack) {
  // Perched from 0 (its ghost fades at 90), flies off at 50 and lands at frame 80 (one track
  // for the flight and the landing), takes off again at 130 (the landing's track stays there
  // as a ghost until 170) and flies on in another track.
  const Eigen::Vector3d landing = Flight(80, 50);
  std::vector<Track> tracks = {
      MakeTrack(0, 0, 90, [](long) -> Eigen::Vector3d { return kPerch; }),
      MakeTrack(1, 50, 170, [&](long f) -> Eigen::Vector3d {
        return f < 80 ? Flight(f, 50) : landing;
      }),
      MakeTrack(2, 130, 220, [&](long f) -> Eigen::Vector3d {
        return landing + Eigen::Vector3d(0, 2.4 * double(f - 130) / 40, 0);
      })};
  const auto out = SpliceDepartures(tracks, 10, DepartureOptions{});
  const Track* bird = AtFrame(out, 0, kPerch);
  ASSERT_NE(bird, nullptr);
  EXPECT_EQ(bird->first_frame(), frame_t(0));
  EXPECT_EQ(bird->last_frame(), frame_t(220));  // both flights, one track
  EXPECT_LT((bird->At(frame_t(100))->position - landing).norm(), 1e-12);
  EXPECT_GT((bird->points.back().position - landing).norm(), 2.0);
  ASSERT_EQ(out.size(), 3u);  // and the two ghosts: the first perch's and the landing's
}

TEST(SpliceDepartures, APerchedNeighbourThatStaysKeepsItsTrack) {
  // The neighbour sits on (lasting far beyond ghost_frames before the input ends): B is
  // another bird taking off next to it, not its ghost's twin.
  std::vector<Track> tracks = {
      MakeTrack(0, 0, 300, [](long) -> Eigen::Vector3d { return kPerch; }),
      MakeTrack(1, 50, 120, [](long f) -> Eigen::Vector3d { return Flight(f, 50); })};
  EXPECT_EQ(SpliceDepartures(tracks, 10, DepartureOptions{}), tracks);
  // Nor when the input ends with it: it sat on past the ghost frames after B's start.
  std::vector<Track> to_the_end = {
      MakeTrack(0, 0, 200, [](long) -> Eigen::Vector3d { return kPerch; }),
      MakeTrack(1, 50, 200, [](long f) -> Eigen::Vector3d { return Flight(f, 50); })};
  EXPECT_EQ(SpliceDepartures(to_the_end, 10, DepartureOptions{}), to_the_end);
  // A track that moves away from the perch after B's start is not a ghost either.
  std::vector<Track> moving = {
      MakeTrack(0, 0, 90,
                [](long f) -> Eigen::Vector3d { return f < 60 ? kPerch : Flight(f, 60); }),
      MakeTrack(1, 50, 120, [](long f) -> Eigen::Vector3d { return Flight(f, 50); })};
  EXPECT_EQ(SpliceDepartures(moving, 10, DepartureOptions{}), moving);
  // B starting farther than the radius from A is someone else.
  std::vector<Track> far = {MakeTrack(0, 0, 90, [](long) -> Eigen::Vector3d { return kPerch; }),
                            MakeTrack(1, 50, 120, [](long f) -> Eigen::Vector3d {
                              return Flight(f, 50) + Eigen::Vector3d(0, 0.3, 0);
                            })};
  EXPECT_EQ(SpliceDepartures(far, 10, DepartureOptions{}), far);
}

TEST(JoinRests, APauseLongerThanTheTrackersGapIsJoined) {
  // Flies to the wall (frames 0..50), sits there unseen for 29 frames, flies on from 80.
  const Eigen::Vector3d wall = Flight(50, 0);
  std::vector<Track> tracks = {
      MakeTrack(3, 0, 50, [](long f) -> Eigen::Vector3d { return Flight(f, 0); }),
      MakeTrack(7, 80, 140, [&](long f) -> Eigen::Vector3d {
        return wall + Eigen::Vector3d(0.02, 2.4 * double(f - 80) / 40, 0);
      })};
  const auto out = JoinRests(tracks, 40, RestOptions{});
  ASSERT_EQ(out.size(), 1u);
  const Track& t = out[0];
  EXPECT_EQ(t.id, track_t(0));
  EXPECT_EQ(t.first_frame(), frame_t(0));
  EXPECT_EQ(t.last_frame(), frame_t(140));
  ASSERT_EQ(t.points.size(), 141u);
  for (long f = 51; f < 80; ++f) {
    const TrackPoint& p = t.points[f];
    EXPECT_TRUE(p.filled) << f;
    EXPECT_EQ(p.n_points, 0);
    // On the straight line from the end (frame 50) to the start (frame 80).
    const Eigen::Vector3d expected = wall + Eigen::Vector3d(0.02, 0, 0) * double(f - 50) / 30;
    EXPECT_NEAR((p.position - expected).norm(), 0, 1e-12) << f;
    EXPECT_NEAR(p.velocity.x(), 0.02 * 40 / 30, 1e-12);
  }
  EXPECT_FALSE(t.points[80].filled);
  // Off: as given; farther or later than the bounds: not joined.
  RestOptions off;
  off.max_gap = 0;
  off.flight_gap = 0;
  off.stopover_gap = 0;
  EXPECT_EQ(JoinRests(tracks, 40, off), tracks);
  RestOptions near;
  near.distance = 0.01;
  EXPECT_EQ(JoinRests(tracks, 40, near).size(), 2u);
  RestOptions soon;
  soon.max_gap = 28;  // the gap is 29 frames
  EXPECT_EQ(JoinRests(tracks, 40, soon).size(), 2u);
  soon.max_gap = 29;
  EXPECT_EQ(JoinRests(tracks, 40, soon).size(), 1u);
}

TEST(JoinRests, TheNearestEndTakesTheStartAndOverlapsNeverJoin) {
  // Two tracks end near where a third begins: the nearer end (2 cm) takes it, the other
  // (8 cm) stays as it was. A fourth begins (frame 30) next to where the first ends (frame
  // 40) and flies off: it overlaps it, so it is not its continuation.
  const Eigen::Vector3d a_end = kPerch + Eigen::Vector3d(0.08, 0, 0);
  std::vector<Track> tracks = {
      MakeTrack(0, 0, 40, [&](long) -> Eigen::Vector3d { return a_end; }),
      MakeTrack(1, 0, 45,
                [](long) -> Eigen::Vector3d { return kPerch + Eigen::Vector3d(0, 0.02, 0); }),
      MakeTrack(2, 70, 100, [](long) -> Eigen::Vector3d { return kPerch; }),
      MakeTrack(3, 30, 90, [&](long f) -> Eigen::Vector3d {
        return a_end + Eigen::Vector3d(0, 0, -2.4 * double(f - 30) / 40);
      })};
  const auto out = JoinRests(tracks, 40, RestOptions{});
  ASSERT_EQ(out.size(), 3u);
  const Track* joined = AtFrame(out, 100, kPerch);
  ASSERT_NE(joined, nullptr);
  EXPECT_EQ(joined->first_frame(), frame_t(0));
  EXPECT_NEAR((joined->points.front().position - (kPerch + Eigen::Vector3d(0, 0.02, 0))).norm(),
              0, 1e-12);
  const Track* first = AtFrame(out, 0, a_end);
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->last_frame(), frame_t(40));  // neither the start at 70 nor the overlap
}

// A track whose velocity is `velocity` at every point (MakeTrack leaves it zero).
Track WithVelocity(Track t, const Eigen::Vector3d& velocity) {
  for (TrackPoint& p : t.points) p.velocity = velocity;
  return t;
}

TEST(JoinRests, ALandingLostOnTheWayDownJoinsTheStillTrackAheadOnItsLine) {
  // Flies along x at 2.4 m/s until frame 50, is lost for 16 frames, sits from frame 67 on,
  // 0.6 m further along the line (it slowed down) and 5 cm off it: more than the rest
  // distance away, and the speed change (2.4 m/s) is more than the tracker joins.
  const Eigen::Vector3d fly(2.4, 0, 0);
  const Eigen::Vector3d seat = Flight(50, 0) + Eigen::Vector3d(0.6, 0.05, 0);
  const auto landing = [&](const Eigen::Vector3d& at, const Eigen::Vector3d& still_velocity) {
    return std::vector<Track>{
        WithVelocity(MakeTrack(0, 0, 50, [](long f) -> Eigen::Vector3d { return Flight(f, 0); }),
                     fly),
        WithVelocity(MakeTrack(1, 67, 120, [&](long) { return at; }), still_velocity)};
  };
  const auto out = JoinRests(landing(seat, Eigen::Vector3d::Zero()), 40, RestOptions{});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].first_frame(), frame_t(0));
  EXPECT_EQ(out[0].last_frame(), frame_t(120));
  EXPECT_TRUE(out[0].points[60].filled);
  EXPECT_NEAR((out[0].points[120].position - seat).norm(), 0, 1e-12);
  // Not a landing: off the line (0.2 m), behind the end, beyond the reach (1.5 x 2.4 m/s x
  // 17 / 40 s + 0.15 m = 1.68 m), a start that is not still (1.3 m/s, over half the end's
  // 2.4 m/s; 1.1 m/s is), too late, or off.
  const Eigen::Vector3d end = Flight(50, 0);
  EXPECT_EQ(JoinRests(landing(end + Eigen::Vector3d(0.6, 0.2, 0), Eigen::Vector3d::Zero()), 40,
                      RestOptions{})
                .size(),
            2u);
  EXPECT_EQ(JoinRests(landing(end + Eigen::Vector3d(-0.3, 0, 0), Eigen::Vector3d::Zero()), 40,
                      RestOptions{})
                .size(),
            2u);
  EXPECT_EQ(JoinRests(landing(end + Eigen::Vector3d(1.70, 0, 0), Eigen::Vector3d::Zero()), 40,
                      RestOptions{})
                .size(),
            2u);
  EXPECT_EQ(JoinRests(landing(end + Eigen::Vector3d(1.66, 0, 0), Eigen::Vector3d::Zero()), 40,
                      RestOptions{})
                .size(),
            1u);
  RestOptions landings;
  landings.stopover_gap = 0;  // a start flying across the end's line is a stop-over (below)
  EXPECT_EQ(JoinRests(landing(seat, Eigen::Vector3d(0, 1.3, 0)), 40, landings).size(), 2u);
  EXPECT_EQ(JoinRests(landing(seat, Eigen::Vector3d(0, 1.1, 0)), 40, landings).size(), 1u);
  RestOptions soon;
  soon.flight_gap = 15;  // the gap is 16 frames
  EXPECT_EQ(JoinRests(landing(seat, Eigen::Vector3d::Zero()), 40, soon).size(), 2u);
  RestOptions off;
  off.flight_gap = 0;
  EXPECT_EQ(JoinRests(landing(seat, Eigen::Vector3d::Zero()), 40, off).size(), 2u);
}

TEST(JoinRests, ATakeOffJoinsTheFlightThatLeadsBackToTheSeat) {
  // Sits until frame 40, is found again flying at frame 55, 0.5 m away on a line (along -y,
  // 2 m/s) that passes 4 cm from the seat; a second sitter 0.3 m to the side of that line
  // ended at the same frame and is not joined.
  const Eigen::Vector3d seat = kPerch;
  const Eigen::Vector3d other = kPerch + Eigen::Vector3d(0.3, 0, 0);
  const Eigen::Vector3d away(0, -2.0, 0);
  const Eigen::Vector3d seen = seat + Eigen::Vector3d(0.04, -0.5, 0);
  std::vector<Track> tracks = {
      MakeTrack(0, 0, 40, [&](long) { return seat; }),
      MakeTrack(1, 0, 40, [&](long) { return other; }),
      WithVelocity(MakeTrack(2, 55, 90,
                             [&](long f) -> Eigen::Vector3d {
                               return seen + away * double(f - 55) / 40;
                             }),
                   away)};
  const auto out = JoinRests(tracks, 40, RestOptions{});
  ASSERT_EQ(out.size(), 2u);
  const Track* joined = AtFrame(out, 0, seat);
  ASSERT_NE(joined, nullptr);
  EXPECT_EQ(joined->last_frame(), frame_t(90));
  EXPECT_NEAR((joined->points[55].position - seen).norm(), 0, 1e-12);
  const Track* left = AtFrame(out, 0, other);
  ASSERT_NE(left, nullptr);
  EXPECT_EQ(left->last_frame(), frame_t(40));
}

TEST(JoinRests, AStopOverNobodySawJoinsTwoLegsOfATrip) {
  // Flies along x at 2 m/s until frame 50, pauses unseen 20 cm further on, leaves along y at
  // 2 m/s and is found again at frame 85, 30 cm from the pause: the two lines of flight meet
  // at the pause (20 cm ahead of the end, 30 cm behind the start).
  const Eigen::Vector3d end = Flight(50, 0);
  const auto legs = [&](const Eigen::Vector3d& seen, const Eigen::Vector3d& leave) {
    return std::vector<Track>{
        WithVelocity(MakeTrack(0, 0, 50, [](long f) -> Eigen::Vector3d { return Flight(f, 0); }),
                     Eigen::Vector3d(2.4, 0, 0)),
        WithVelocity(MakeTrack(1, 85, 120,
                               [&](long f) -> Eigen::Vector3d {
                                 return seen + leave * double(f - 85) / 40;
                               }),
                     leave)};
  };
  const Eigen::Vector3d seen = end + Eigen::Vector3d(0.2, 0.3, 0), away(0, 2, 0);
  const auto out = JoinRests(legs(seen, away), 40, RestOptions{});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].last_frame(), frame_t(120));
  EXPECT_TRUE(out[0].points[70].filled);
  // Not a stop-over: the lines pass 20 cm apart, the start flies towards the pause (its
  // backward line meets the end's behind it), or the gap (34 frames) is too long; or off.
  EXPECT_EQ(JoinRests(legs(seen + Eigen::Vector3d(0, 0, 0.2), away), 40, RestOptions{}).size(),
            2u);
  EXPECT_EQ(JoinRests(legs(seen, -away), 40, RestOptions{}).size(), 2u);
  RestOptions soon;
  soon.stopover_gap = 33;
  EXPECT_EQ(JoinRests(legs(seen, away), 40, soon).size(), 2u);
  soon.stopover_gap = 34;
  EXPECT_EQ(JoinRests(legs(seen, away), 40, soon).size(), 1u);
  // A straight flight through the gap (parallel lines) is one too.
  EXPECT_EQ(JoinRests(legs(end + Eigen::Vector3d(1.0, 0.03, 0), Eigen::Vector3d(2.4, 0, 0)), 40,
                      RestOptions{})
                .size(),
            1u);
}

// Birds that sit on perches 0.6 m apart, unseen for 25 to 50 frames in the middle of each
// stay (a rest longer than the tracker's --max-gap; every third stay 150 frames, longer than
// any join), and fly to another perch at 2.4 m/s, unseen for the last 16 frames before they
// land (a landing lost on the way down).
std::vector<CandidateFrame> PerchScene(int frames, int birds, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> stay(250, 400), pause(25, 50);
  std::normal_distribution<double> noise(0.0, 0.004);
  std::vector<CandidateFrame> out(frames);
  for (int f = 0; f < frames; ++f) out[f].frame = frame_t(f);
  const auto perch = [](int k) {
    return Eigen::Vector3d(0.5 + 0.6 * (k % 8), 0.4 + 0.6 * (k / 8), 1.5);
  };
  for (int b = 0; b < birds; ++b) {
    int at = 2 * b;  // perches 0..15; bird b starts on 2b
    int f = 0;
    for (int visit = 0; f < frames; ++visit) {
      const int sit = stay(rng), hidden = visit % 3 == 2 ? 150 : pause(rng);
      const int hide_from = f + sit / 4;
      for (int g = f; g < std::min(frames, f + sit); ++g) {
        if (g >= hide_from && g < hide_from + hidden) continue;
        Candidate c;
        c.position_in_world = perch(at) + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
        c.n_points = 30;
        out[g].candidates.push_back(c);
      }
      f += sit;
      // Fly to the perch two along (wrapping), straight at 2.4 m/s.
      const int to = (at + 2 + 3 * (b % 2)) % 16;
      const Eigen::Vector3d a = perch(at), d = perch(to) - perch(at);
      const int n = std::max(20, static_cast<int>(d.norm() / 2.4 * 40));
      for (int g = 0; g < n && f + g < frames; ++g) {
        if (g >= n - 16) continue;  // lost on the way down
        Candidate c;
        c.position_in_world = a + d * (double(g + 1) / n) +
                              Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
        c.n_points = 30;
        out[f + g].candidates.push_back(c);
      }
      f += n;
      at = to;
    }
  }
  return out;
}

// Tracks ordered as the tracker numbers them (first frame, first position), ids ignored.
std::vector<std::vector<TrackPoint>> Points(std::vector<Track> tracks) {
  std::sort(tracks.begin(), tracks.end(), [](const Track& a, const Track& b) {
    const auto& p = a.points.front();
    const auto& q = b.points.front();
    return std::make_tuple(p.frame.value(), p.position.x(), p.position.y(), p.position.z()) <
           std::make_tuple(q.frame.value(), q.position.x(), q.position.y(), q.position.z());
  });
  std::vector<std::vector<TrackPoint>> out;
  for (const Track& t : tracks) out.push_back(t.points);
  return out;
}

TEST(RestJoiner, JoinsAStreamAsJoinRestsJoinsTheWholeInputInBoundedMemory) {
  const auto frames = PerchScene(6000, 6, 7);
  TrackerOptions options;
  const std::vector<Track> tracked = TrackCandidates(frames, options);
  const std::vector<Track> batch = JoinRests(tracked, options.fps, RestOptions{});
  // The scene has rests and lost landings to join: far fewer tracks once joined.
  ASSERT_GT(tracked.size(), 60u);
  EXPECT_LT(batch.size() * 2, tracked.size());
  Tracker tracker(options);
  RestJoiner joiner(RestOptions{}, options.fps, TrackerOutputLag(options));
  std::vector<Track> streamed;
  std::map<long, TrackPoint> firsts;
  std::size_t most_held = 0;
  const auto keep = [&](std::vector<TrackStart> starts, std::vector<Track> done) {
    for (const TrackStart& s : starts) firsts[s.id.value()] = s.first;
    for (const Track& t : done) {
      // Each track's announced start is its first point.
      ASSERT_TRUE(firsts.count(t.id.value())) << t.id.value();
      EXPECT_EQ(firsts[t.id.value()].frame, t.points.front().frame);
      EXPECT_EQ(firsts[t.id.value()].position, t.points.front().position);
      EXPECT_EQ(firsts[t.id.value()].velocity, t.points.front().velocity);
    }
  };
  for (const CandidateFrame& f : frames) {
    tracker.Push(f);
    std::vector<TrackStart> starts = tracker.TakeStarted();
    std::vector<Track> done = tracker.TakeFinished();
    keep(starts, done);
    for (Track& t : joiner.Push(f.frame.value(), starts, std::move(done))) {
      streamed.push_back(std::move(t));
    }
    most_held = std::max(most_held, joiner.held());
  }
  std::vector<Track> last = tracker.Finish();
  std::vector<TrackStart> starts = tracker.TakeStarted();
  keep(starts, last);
  for (Track& t : joiner.Finish(starts, std::move(last))) streamed.push_back(std::move(t));
  EXPECT_EQ(Points(streamed), Points(batch));
  EXPECT_EQ(joiner.joined(), static_cast<long>(tracked.size() - streamed.size()));
  // What is held: each bird's chain of joined tracks since its last unjoinable pause (3
  // stays, about 1100 frames: a dozen tracks) and the tracks of the last settling window;
  // not growing with the input. Measured: at most 44 of the 212 tracks.
  EXPECT_LT(most_held, 60u);
  EXPECT_LT(most_held * 3, tracked.size());
  RecordProperty("most_held", static_cast<int>(most_held));
  RecordProperty("tracks", static_cast<int>(tracked.size()));
  // Off: the tracks pass through.
  RestOptions off;
  off.max_gap = 0;
  off.flight_gap = 0;
  off.stopover_gap = 0;
  RestJoiner none(off, options.fps, 0);
  EXPECT_EQ(none.Push(5, {}, tracked), tracked);
}

TEST(FollowTwins, ATrackThatEndsBesideItsTwinGoesOnWithIt) {
  // A and B are the two halves of one perched bird's cloud, 10 cm apart; A ends at frame 40
  // when they merge, B goes on to frame 100 (the range's last frame) and then flies.
  const Eigen::Vector3d half = kPerch + Eigen::Vector3d(0.10, 0, 0);
  const auto b_at = [&](long f) -> Eigen::Vector3d {
    return f <= 60 ? half : half + Eigen::Vector3d(0, 2.4 * double(f - 60) / 40, 0);
  };
  const std::vector<Track> tracks = {MakeTrack(0, 0, 40, [](long) { return kPerch; }),
                                     MakeTrack(1, 10, 100, b_at)};
  const auto out = FollowTwins(tracks, TwinOptions{});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].id, track_t(0));
  EXPECT_EQ(out[0].first_frame(), frame_t(0));
  EXPECT_EQ(out[0].last_frame(), frame_t(100));
  EXPECT_NEAR((out[0].points[40].position - kPerch).norm(), 0, 1e-12);
  EXPECT_NEAR((out[0].points[41].position - half).norm(), 0, 1e-12);
  EXPECT_NEAR((out[0].points[100].position - b_at(100)).norm(), 0, 1e-12);
  EXPECT_EQ(out[1], tracks[1]);  // the twin keeps its points
  // Not a twin: 15 cm away, near for only the last 3 of the 5 frames, or off.
  const std::vector<Track> far = {MakeTrack(0, 0, 40, [](long) { return kPerch; }),
                                  MakeTrack(1, 10, 100, [](long) -> Eigen::Vector3d {
                                    return kPerch + Eigen::Vector3d(0.15, 0, 0);
                                  })};
  EXPECT_EQ(FollowTwins(far, TwinOptions{}), far);
  const std::vector<Track> late = {MakeTrack(0, 0, 40, [](long) { return kPerch; }),
                                   MakeTrack(1, 38, 100, b_at)};
  EXPECT_EQ(FollowTwins(late, TwinOptions{}), late);
  TwinOptions off;
  off.distance = 0;
  EXPECT_EQ(FollowTwins(tracks, off), tracks);
  // A chain: C is B's twin after B ends at 70; A goes on with B, then with C.
  const std::vector<Track> chain = {
      MakeTrack(0, 0, 40, [](long) { return kPerch; }),
      MakeTrack(1, 10, 70, [&](long) { return half; }),
      MakeTrack(2, 50, 100, [&](long) -> Eigen::Vector3d {
        return half + Eigen::Vector3d(0, 0.05, 0);
      })};
  const auto chained = FollowTwins(chain, TwinOptions{});
  EXPECT_EQ(chained[0].last_frame(), frame_t(100));
  EXPECT_EQ(chained[1].last_frame(), frame_t(100));
  EXPECT_NE(testing::ErrorOf([&] { FollowTwins(tracks, TwinOptions{-1, 5}); })
                .find("--twin-distance"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] { FollowTwins(tracks, TwinOptions{0.1, 0}); })
                .find("--twin-frames must be in [1, 100000]"),
            std::string::npos);
}

TEST(ExtendEnds, ATrackThatStopsBeforeTheLastFrameFollowsTheCandidatesToIt) {
  // The track ends at frame 30 on the approach; the landed bird's candidates are there from
  // frame 34 to the last frame (50), 8 cm further on, with a miss at 40; a ghost 1 m away.
  const Eigen::Vector3d landing = kPerch + Eigen::Vector3d(0.08, 0, 0);
  std::vector<Track> tracks = {MakeTrack(0, 0, 30, [](long) -> Eigen::Vector3d { return kPerch; })};
  std::vector<CandidateFrame> frames(51);
  for (long f = 0; f <= 50; ++f) {
    frames[f].frame = frame_t(f);
    Candidate ghost;
    ghost.position_in_world = kPerch + Eigen::Vector3d(0, 1, 0);
    frames[f].candidates.push_back(ghost);
    if (f >= 34 && f != 40) {
      Candidate c;
      c.position_in_world = landing;
      c.n_points = 30;
      frames[f].candidates.push_back(c);
    }
  }
  TrackerOptions o;  // link 0.10 + 0.02 per frame: 0.18 m at frame 34, the bird is 0.08 away
  const auto out = ExtendEnds(tracks, frames, o, EndOptions{40});
  ASSERT_EQ(out.size(), 1u);
  const Track& t = out[0];
  EXPECT_EQ(t.last_frame(), frame_t(50));
  ASSERT_EQ(t.points.size(), 51u);
  EXPECT_TRUE(t.points[31].filled && t.points[33].filled && t.points[40].filled);
  EXPECT_FALSE(t.points[34].filled);
  EXPECT_EQ(t.points[34].n_points, 30);
  EXPECT_NEAR((t.points[32].position - (kPerch + Eigen::Vector3d(0.04, 0, 0))).norm(), 0, 1e-12);
  EXPECT_NEAR((t.points.back().position - landing).norm(), 0, 1e-12);
  // Off; too early an end (more than extend_end frames before the last); nothing near.
  EXPECT_EQ(ExtendEnds(tracks, frames, o, EndOptions{0}), tracks);
  EXPECT_EQ(ExtendEnds(tracks, frames, o, EndOptions{19}), tracks);  // 20 frames before the last
  std::vector<CandidateFrame> far = frames;
  for (auto& f : far) {
    for (auto& c : f.candidates) c.position_in_world += Eigen::Vector3d(0, 0, 0.5);
  }
  EXPECT_EQ(ExtendEnds(tracks, far, o, EndOptions{40}), tracks);
  EXPECT_NE(testing::ErrorOf([&] { ExtendEnds(tracks, frames, o, EndOptions{-1}); })
                .find("--extend-end"),
            std::string::npos);
}

TEST(SpliceDepartures, BadOptionsNameTheFlag) {
  DepartureOptions o;
  o.radius = -1;
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("--departure-radius"), std::string::npos);
  o = {};
  o.stay_distance = std::nan("");
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("--departure-stay-distance"),
            std::string::npos);
  o = {};
  o.ghost_frames = -3;
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("--departure-ghost-frames"),
            std::string::npos);
  RestOptions r;
  r.max_gap = -1;
  EXPECT_NE(testing::ErrorOf([&] { r.Check(); }).find("--rest-gap must be in [0, 100000]"),
            std::string::npos);
  r = {};
  r.distance = std::nan("");
  EXPECT_NE(testing::ErrorOf([&] { r.Check(); }).find("--rest-distance"), std::string::npos);
  r = {};
  r.flight_gap = -2;
  EXPECT_NE(testing::ErrorOf([&] { r.Check(); }).find("--flight-gap"), std::string::npos);
  r = {};
  r.flight_speed = 0;  // a still "flying" end would have no line of flight
  EXPECT_NE(testing::ErrorOf([&] { r.Check(); }).find("--flight-speed must be > 0"),
            std::string::npos);
  r = {};
  r.stopover_gap = -1;
  EXPECT_NE(testing::ErrorOf([&] { r.Check(); }).find("--stopover-gap"), std::string::npos);
  r = {};
  r.flight_lateral = std::nan("");
  EXPECT_NE(testing::ErrorOf([&] { r.Check(); }).find("--flight-lateral"), std::string::npos);
  r = {};
  r.flight_reach = -1;
  EXPECT_NE(testing::ErrorOf([&] { r.Check(); }).find("--flight-reach"), std::string::npos);
  r = {};
  r.still_share = 1;
  EXPECT_NE(testing::ErrorOf([&] { r.Check(); }).find("--still-share must be below 1"),
            std::string::npos);
}

}  // namespace
}  // namespace aviary
