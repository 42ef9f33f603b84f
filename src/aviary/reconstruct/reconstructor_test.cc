#include "aviary/reconstruct/reconstructor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "aviary/geometry/occluders.h"
#include "aviary/geometry/synthetic_rig.h"
#include "aviary/geometry/triangulation.h"
#include "aviary/reconstruct/methods.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

using reconstruct_internal::GhostFilter;
using reconstruct_internal::PointGrid;

Rig TestRig() {
  BoxRigOptions o;
  o.width = 480;
  o.height = 300;
  o.distortion = {-0.08, 0.02, 0.0005, -0.0003, 0};
  return MakeBoxRig(o);
}

const Rig& rig_for_pairs() {
  static const Rig rig = TestRig();
  return rig;
}

std::vector<DetectionCamera> CamerasOf(const Rig& rig) {
  std::vector<DetectionCamera> out;
  for (const Camera& c : rig.cameras()) out.push_back({c.name(), c.width(), c.height()});
  return out;
}

// The mask of the pixels of `cam` whose ray `hit` accepts, as runs (row by row).
template <typename Hit>
InstanceMask RayMask(const Camera& cam, long view, frame_t frame, Hit hit) {
  InstanceMask mask;
  mask.camera = camera_t(view);
  mask.frame = frame;
  for (int r = 0; r < cam.height(); ++r) {
    int begin = -1;
    for (int col = 0; col <= cam.width(); ++col) {
      bool in = false;
      if (col < cam.width()) {
        const auto ray = cam.Unproject(Eigen::Vector2d(col, r));
        in = ray && hit(*ray);
      }
      if (in && begin < 0) begin = col;
      if (!in && begin >= 0) {
        mask.runs.push_back({r, begin, col});
        begin = -1;
      }
    }
  }
  return mask;
}

// Exact masks of spheres: the pixels whose ray passes within `radius` of a centre (no
// occlusion: one mask per sphere and view where any pixel is hit).
DetectionFrame SphereFrame(const Rig& rig, long frame, const std::vector<Eigen::Vector3d>& centres,
                           double radius) {
  DetectionFrame out;
  out.frame = frame_t(frame);
  out.views.resize(rig.size());
  for (std::size_t v = 0; v < rig.size(); ++v) {
    const Camera& cam = rig.cameras()[v];
    for (const Eigen::Vector3d& c : centres) {
      InstanceMask mask = RayMask(cam, static_cast<long>(v), out.frame, [&](const auto& ray) {
        const Eigen::Vector3d d = c - ray.origin;
        const double along = d.dot(ray.direction);
        return along > 0 && (d - along * ray.direction).norm() <= radius;
      });
      if (!mask.runs.empty()) out.views[v].push_back(std::move(mask));
    }
  }
  return out;
}

std::vector<CandidateFrame> RunAll(Reconstructor& r, const std::vector<DetectionFrame>& frames) {
  std::vector<CandidateFrame> out;
  for (const auto& f : frames) {
    if (auto c = r.Push(f)) out.push_back(*c);
  }
  for (auto& c : r.Flush()) out.push_back(c);
  return out;
}

double NearestDistance(const CandidateFrame& f, const Eigen::Vector3d& x) {
  double best = 1e9;
  for (const auto& c : f.candidates) best = std::min(best, (c.position_in_world - x).norm());
  return best;
}

// Spheres of a jackdaw body's width (the cloud of a sphere is longer along the rays than the
// sphere: the silhouettes' visual hull).
constexpr double kRadius = 0.045;
const std::vector<Eigen::Vector3d> kBirds = {{2.0, 1.0, 1.2}, {3.5, 1.6, 0.8}, {4.4, 0.7, 1.7}};

TEST(Pointcloud, ExactSpheresGiveCandidatesWithinOneCentimetre) {
  const Rig rig = TestRig();
  std::vector<DetectionFrame> frames;
  for (long f = 0; f < 3; ++f) frames.push_back(SphereFrame(rig, f, kBirds, kRadius));
  ReconstructOptions options;
  options.threads = 1;
  auto r = MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), options);
  const auto out = RunAll(*r, frames);
  ASSERT_EQ(out.size(), 3u);
  for (long f = 0; f < 3; ++f) {
    EXPECT_EQ(out[f].frame, frame_t(f));
    ASSERT_EQ(out[f].candidates.size(), kBirds.size()) << "frame " << f;
    for (const auto& b : kBirds) EXPECT_LT(NearestDistance(out[f], b), 0.01) << b.transpose();
    for (const auto& c : out[f].candidates) {
      EXPECT_GE(c.n_points, 10);
      EXPECT_GT(c.extent.minCoeff(), 0.04);  // a 9 cm sphere: its cloud is about as wide
      EXPECT_LT(c.extent.maxCoeff(), 0.3);  // and longer along the rays, but not 30 cm
    }
  }
  // Same output whatever the number of threads.
  options.threads = 2;
  auto parallel = MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), options);
  EXPECT_EQ(RunAll(*parallel, frames), out);
}

// The options with the pointcloud's mask rules off (strong pairs, the split and merge by
// masks, ownership).
ReconstructOptions WithoutMaskRules(ReconstructOptions options) {
  options.pair_share = 0;
  options.mask_split_views = 0;
  options.mask_merge_distance = 0;
  options.min_own_views = 0;
  return options;
}

TEST(Pointcloud, NeighboursOnAPerchStayTwoBirds) {
  // Two birds 12 cm apart (3 cm between the spheres), as on a perch; their clouds touch.
  const std::vector<Eigen::Vector3d> pair = {{3.0, 1.2, 1.5}, {3.12, 1.2, 1.5}};
  std::vector<DetectionFrame> frames;
  for (long f = 0; f < 3; ++f) frames.push_back(SphereFrame(rig_for_pairs(), f, pair, kRadius));
  ReconstructOptions options;
  options.threads = 1;
  auto r = MakeReconstructor(ReconstructMethod::kPointcloud, rig_for_pairs(), CamerasOf(rig_for_pairs()), options);
  const auto out = RunAll(*r, frames);
  ASSERT_EQ(out.size(), 3u);
  for (const auto& f : out) {
    ASSERT_EQ(f.candidates.size(), 2u) << "frame " << f.frame.value();
    for (const auto& b : pair) EXPECT_LT(NearestDistance(f, b), 0.03) << b.transpose();
  }
  const ReconstructOptions off = WithoutMaskRules(options);
  auto plain = MakeReconstructor(ReconstructMethod::kPointcloud, rig_for_pairs(), CamerasOf(rig_for_pairs()), off);
  // What the mask rules are for: without them the two clouds are one candidate between the birds.
  for (const auto& f : RunAll(*plain, frames)) EXPECT_EQ(f.candidates.size(), 1u);
}

// Without the mask rules the two touching clouds above are one cluster; --halve-extent cuts
// it in two, one half per bird, unless it reaches within --halve-floor of the floor.
TEST(Pointcloud, HalvingCutsTwoTouchingBirdsApartAwayFromTheFloor) {
  ReconstructOptions options;
  options.threads = 1;
  options = WithoutMaskRules(options);
  options.halve_extent = 0.15;
  const auto candidates = [&](double z, double floor) {
    const std::vector<Eigen::Vector3d> pair = {{3.0, 1.2, z}, {3.12, 1.2, z}};
    std::vector<DetectionFrame> frames;
    for (long f = 0; f < 3; ++f) frames.push_back(SphereFrame(rig_for_pairs(), f, pair, kRadius));
    ReconstructOptions o = options;
    o.halve_floor = floor;
    auto r = MakeReconstructor(ReconstructMethod::kPointcloud, rig_for_pairs(),
                               CamerasOf(rig_for_pairs()), o);
    std::vector<int> counts;
    for (const auto& f : RunAll(*r, frames)) {
      counts.push_back(static_cast<int>(f.candidates.size()));
      if (f.candidates.size() != 2) continue;
      // Each half's mean within 5 cm of its bird (the one candidate between them is 6 cm off).
      for (const auto& b : pair) EXPECT_LT(NearestDistance(f, b), 0.05) << b.transpose();
    }
    return counts;
  };
  EXPECT_EQ(candidates(1.5, 0), std::vector<int>({2, 2, 2}));
  EXPECT_EQ(candidates(1.5, 0.4), std::vector<int>({2, 2, 2}));  // far above the floor
  EXPECT_EQ(candidates(0.3, 0), std::vector<int>({2, 2, 2}));
  EXPECT_EQ(candidates(0.3, 0.4), std::vector<int>({1, 1, 1}));  // its lowest points within 0.4 m
  options.halve_extent = 0;  // the pair low down is one cluster without the halving
  EXPECT_EQ(candidates(0.3, 0), std::vector<int>({1, 1, 1}));
}

TEST(Stereo, ExactSpheresGiveCandidatesWithinOneCentimetre) {
  const Rig rig = TestRig();
  std::vector<DetectionFrame> frames = {SphereFrame(rig, 5, kBirds, 0.06)};
  auto r = MakeReconstructor(ReconstructMethod::kStereo, rig, CamerasOf(rig), {});
  auto first = r->Push(frames[0]);  // no delay
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->frame, frame_t(5));
  ASSERT_EQ(first->candidates.size(), kBirds.size());
  for (const auto& b : kBirds) EXPECT_LT(NearestDistance(*first, b), 0.01);
  for (const auto& c : first->candidates) {
    EXPECT_GE(c.n_points, 3);  // views triangulated
    EXPECT_EQ(c.extent, Eigen::Vector3d::Zero());
  }
  EXPECT_TRUE(r->Flush().empty());
}

TEST(Reconstruct, EmptyFramesGiveEmptyCandidateFramesInOrder) {
  const Rig rig = TestRig();
  for (auto method : {ReconstructMethod::kPointcloud, ReconstructMethod::kStereo}) {
    auto r = MakeReconstructor(method, rig, CamerasOf(rig), {});
    std::vector<DetectionFrame> frames;
    for (long f : {3, 4, 9}) frames.push_back({frame_t(f), std::vector<std::vector<InstanceMask>>(rig.size())});
    const auto out = RunAll(*r, frames);
    ASSERT_EQ(out.size(), 3u) << ToString(method);
    EXPECT_EQ(out[0].frame, frame_t(3));
    EXPECT_EQ(out[2].frame, frame_t(9));
    for (const auto& f : out) EXPECT_TRUE(f.candidates.empty());
  }
}

TEST(Pointcloud, AnswersOneFrameLate) {
  const Rig rig = TestRig();
  auto r = MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), {});
  EXPECT_FALSE(r->Push(SphereFrame(rig, 0, kBirds, kRadius)).has_value());
  const auto out = r->Push(SphereFrame(rig, 1, kBirds, kRadius));
  ASSERT_TRUE(out.has_value());
  EXPECT_EQ(out->frame, frame_t(0));
  EXPECT_EQ(out->candidates.size(), kBirds.size());
}

TEST(Pointcloud, AFrameAloneIsAllGhosts) {
  // No previous or next frame within reach: the ghost filter removes everything; a bird that
  // jumps farther than rho between frames is filtered too.
  const Rig rig = TestRig();
  auto r = MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), {});
  const auto out = RunAll(*r, {SphereFrame(rig, 0, kBirds, kRadius),
                               SphereFrame(rig, 1, {{2.0, 1.5, 1.2}}, 0.06)});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(out[0].candidates.empty());
  EXPECT_TRUE(out[1].candidates.empty());
}

TEST(GhostFilter, KeepsPointsWithANeighbourInAnAdjacentFrame) {
  const std::vector<Eigen::Vector3f> previous = {{0, 0, 0}}, next = {{1, 1, 1}};
  const std::vector<Eigen::Vector3f> points = {{0.04f, 0, 0}, {1, 1, 1.049f}, {0.5f, 0.5f, 0.5f},
                                               {0.051f, 0, 0}, {-0.03f, -0.03f, -0.02f}};
  const PointGrid gp(previous, 0.05), gn(next, 0.05);
  EXPECT_EQ(GhostFilter(points, &gp, &gn), (std::vector<char>{1, 1, 0, 0, 1}));
  EXPECT_EQ(GhostFilter(points, nullptr, &gn), (std::vector<char>{0, 1, 0, 0, 0}));
  EXPECT_EQ(GhostFilter(points, nullptr, nullptr), (std::vector<char>(5, 0)));
  // Against brute force on a grid of points straddling cell borders.
  std::vector<Eigen::Vector3f> cloud, queries;
  for (int k = 0; k < 400; ++k) cloud.emplace_back(0.013f * (k % 20), 0.017f * (k / 20), 0.5f);
  for (int k = 0; k < 400; ++k) queries.emplace_back(0.011f * (k % 23), 0.019f * (k / 23), 0.52f + 0.0003f * k);
  const PointGrid g(cloud, 0.03);
  const auto keep = GhostFilter(queries, &g, nullptr);
  for (std::size_t k = 0; k < queries.size(); ++k) {
    bool near = false;
    for (const auto& c : cloud) near |= (c - queries[k]).squaredNorm() <= 0.03f * 0.03f;
    EXPECT_EQ(keep[k] != 0, near) << k;
  }
}

TEST(TriangulateRays, MatchesTheDlt) {
  const Rig rig = TestRig();
  const Camera& a = rig.cameras()[0];
  const Camera& b = rig.cameras()[2];
  for (const auto& x : kBirds) {
    const auto pa = a.Project(x), pb = b.Project(x);
    ASSERT_TRUE(pa && pb);
    Eigen::Vector3d y;
    ASSERT_TRUE(reconstruct_internal::TriangulateRays(a, a.Unproject(*pa)->direction, b,
                                                      b.Unproject(*pb)->direction, &y));
    EXPECT_LT((y - x).norm(), 1e-9);
    const auto dlt = TriangulateDlt(a, *pa + Eigen::Vector2d(0.3, -0.2), b, *pb);
    ASSERT_TRUE(reconstruct_internal::TriangulateRays(
        a, a.Unproject(*pa + Eigen::Vector2d(0.3, -0.2))->direction, b,
        b.Unproject(*pb)->direction, &y));
    EXPECT_LT((y - dlt.point_in_world).norm(), 1e-4);  // same equations, other weighting
  }
}

// Three frames of two spheres: `seen` found in every view, `missed` not found in the first
// two of the views that see it (it must be seen by at least five).
// Three frames of two spheres: `seen` masked in every view, `partial` only in the views
// `keep` accepts.
template <typename Keep>
std::vector<DetectionFrame> PartlyMasked(const Rig& rig, const Eigen::Vector3d& seen,
                                         const Eigen::Vector3d& partial, Keep keep) {
  std::vector<DetectionFrame> frames;
  for (long f = 0; f < 3; ++f) {
    DetectionFrame frame = SphereFrame(rig, f, {seen}, kRadius);
    const DetectionFrame b = SphereFrame(rig, f, {partial}, kRadius);
    for (std::size_t v = 0; v < rig.size(); ++v) {
      if (!keep(static_cast<int>(v))) continue;
      for (const auto& m : b.views[v]) frame.views[v].push_back(m);
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

// The views that see x.
std::vector<int> Seeing(const Rig& rig, const Eigen::Vector3d& x) {
  std::vector<int> seeing;
  for (std::size_t v = 0; v < rig.size(); ++v) {
    if (rig.cameras()[v].Sees(x)) seeing.push_back(static_cast<int>(v));
  }
  return seeing;
}

std::vector<DetectionFrame> MissedInTwoViews(const Rig& rig, const Eigen::Vector3d& seen,
                                             const Eigen::Vector3d& missed) {
  const std::vector<int> seeing = Seeing(rig, missed);
  EXPECT_GE(seeing.size(), 5u);
  return PartlyMasked(rig, seen, missed,
                      [&](int v) { return v != seeing.at(0) && v != seeing.at(1); });
}

// The candidate of `f` within 3 cm of `x`, or null.
const Candidate* CandidateNear(const CandidateFrame& f, const Eigen::Vector3d& x) {
  for (const auto& c : f.candidates) {
    if ((c.position_in_world - x).norm() < 0.03) return &c;
  }
  return nullptr;
}

TEST(Pointcloud, ABirdMissedInTwoViewsGivesWeakPointsInsteadOfNone) {
  const Rig rig = TestRig();
  const Eigen::Vector3d bird = kBirds[0], other = kBirds[1];
  // The detector missed `bird` in two of the views that see it; `other` is seen everywhere.
  const std::vector<DetectionFrame> frames = MissedInTwoViews(rig, other, bird);
  ReconstructOptions options;
  options.threads = 1;
  auto strict = MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), options);
  const auto lost = RunAll(*strict, frames);
  ASSERT_EQ(lost.size(), 3u);
  for (const auto& f : lost) {
    EXPECT_EQ(CandidateNear(f, bird), nullptr);  // two vetoes: every point of the bird fails
    ASSERT_NE(CandidateNear(f, other), nullptr);
    EXPECT_EQ(CandidateNear(f, other)->weak_points, 0);
  }
  options.weak_max_vetoes = 2;
  options.weak_joint = true;  // as before 2026-12-18
  auto weak = MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), options);
  const auto found = RunAll(*weak, frames);
  ASSERT_EQ(found.size(), 3u);
  for (const auto& f : found) {
    const Candidate* c = CandidateNear(f, bird);
    ASSERT_NE(c, nullptr) << "frame " << f.frame.value();
    EXPECT_GT(c->weak_points, c->n_points / 2);  // mostly weak: the two views veto most points
    ASSERT_NE(CandidateNear(f, other), nullptr);
    // Seen by every view: its points pass, but for stray pairs at the edge of its visual hull
    // that two views veto (dropped without the weak rule).
    EXPECT_LT(CandidateNear(f, other)->weak_points, CandidateNear(f, other)->n_points / 4)
        << CandidateNear(f, other)->n_points;
    EXPECT_LT(NearestDistance(f, other), 0.01);
  }
  // Weak points clustered apart (the default): the same two birds, but `other`'s candidate is
  // the strict run's, weak edge pairs and all left out, and `bird`'s is all weak points.
  options.weak_joint = false;  // the default
  auto apart = MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), options);
  const auto separate = RunAll(*apart, frames);
  ASSERT_EQ(separate.size(), 3u);
  for (std::size_t k = 0; k < separate.size(); ++k) {
    const CandidateFrame& f = separate[k];
    EXPECT_EQ(f.candidates.size(), found[k].candidates.size());
    const Candidate* c = CandidateNear(f, bird);
    ASSERT_NE(c, nullptr) << "frame " << f.frame.value();
    EXPECT_EQ(c->weak_points, c->n_points);
    const Candidate* o = CandidateNear(f, other);
    ASSERT_NE(o, nullptr);
    EXPECT_EQ(*o, *CandidateNear(lost[k], other));
  }
}

TEST(Pointcloud, ViewsWhoseSightLineAnOccluderBlocksAbstain) {
  const Rig rig = TestRig();
  const Eigen::Vector3d bird = kBirds[0], other = kBirds[1];
  // `bird` missing from two of the views that see it, as if a pole stood in front of it there.
  const std::vector<DetectionFrame> frames = MissedInTwoViews(rig, other, bird);
  const std::vector<int> seeing = Seeing(rig, bird);
  testing::TempDir dir;
  // A short vertical post of radius 8 cm (wider than the bird seen from there) halfway along
  // each hidden view's sight line to the bird.
  auto posts = [&](double offset) {
    Occluders o;
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d centre = rig.cameras()[seeing[k]].CentreInWorld();
      Eigen::Vector3d mid = 0.5 * (centre + bird);
      const Eigen::Vector3d side = (bird - centre).cross(Eigen::Vector3d::UnitZ()).normalized();
      mid += offset * side;
      o.capsules.push_back({mid - Eigen::Vector3d(0, 0, 0.3), mid + Eigen::Vector3d(0, 0, 0.3), 0.08});
    }
    return o;
  };
  WriteOccluders(dir / "posts.toml", posts(0));
  WriteOccluders(dir / "aside.toml", posts(0.5));  // half a metre to the side: hides nothing
  ReconstructOptions options;
  options.threads = 1;
  for (const char* file : {"", "aside.toml"}) {
    options.occluders = *file ? (dir / file).string() : "";
    auto r = MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), options);
    const auto out = RunAll(*r, frames);
    ASSERT_EQ(out.size(), 3u);
    for (const auto& f : out) {
      EXPECT_EQ(CandidateNear(f, bird), nullptr) << file;  // two vetoes
      EXPECT_NE(CandidateNear(f, other), nullptr) << file;
    }
  }
  options.occluders = (dir / "posts.toml").string();
  auto r = MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), options);
  const auto out = RunAll(*r, frames);
  ASSERT_EQ(out.size(), 3u);
  for (const auto& f : out) {
    const Candidate* c = CandidateNear(f, bird);
    ASSERT_NE(c, nullptr) << "frame " << f.frame.value();
    EXPECT_LT(NearestDistance(f, bird), 0.01);
    EXPECT_EQ(c->weak_points, 0);  // strong points: the hidden views did not vote
    EXPECT_LT(NearestDistance(f, other), 0.01);
    EXPECT_EQ(f.candidates.size(), 2u);
  }
  // A point at an occluder is not hidden by it (a shadow on a tray, the top of a perch): with
  // a box around the bird every sight line enters the box before the bird's points, and yet
  // the two views veto them.
  Occluders box;
  box.boxes.push_back({bird - Eigen::Vector3d::Constant(0.15), bird + Eigen::Vector3d::Constant(0.15)});
  WriteOccluders(dir / "box.toml", box);
  options.occluders = (dir / "box.toml").string();
  auto boxed = MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), options);
  for (const auto& f : RunAll(*boxed, frames)) EXPECT_EQ(CandidateNear(f, bird), nullptr);
}

// A bird behind posts in every view that sees it but two: no third view can confirm it.
// --occluded-pair-views keeps the two views' points when at least that many views are
// hidden, and not when one view sees the place without a mask (a veto).
TEST(Pointcloud, ABirdOnlyTwoViewsCanSeeIsKeptWithOccludedPairViews) {
  const Rig rig = TestRig();
  const Eigen::Vector3d bird = kBirds[0], other = kBirds[1];
  const std::vector<int> seeing = Seeing(rig, bird);
  ASSERT_GE(seeing.size(), 5u);
  const std::vector<DetectionFrame> frames =
      PartlyMasked(rig, other, bird, [&](int v) { return v == seeing[0] || v == seeing[1]; });
  // A post of radius 8 cm halfway along the sight line of every other view that sees the
  // bird; `open` of them left out (that view then sees the bird's place, without a mask).
  testing::TempDir dir;
  auto posts = [&](int open) {
    Occluders o;
    for (std::size_t k = 2; k + open < seeing.size(); ++k) {
      const Eigen::Vector3d mid = 0.5 * (rig.cameras()[seeing[k]].CentreInWorld() + bird);
      o.capsules.push_back({mid - Eigen::Vector3d(0, 0, 0.3), mid + Eigen::Vector3d(0, 0, 0.3), 0.08});
    }
    return o;
  };
  WriteOccluders(dir / "all.toml", posts(0));
  WriteOccluders(dir / "one_open.toml", posts(1));
  const auto found = [&](const std::string& file, int occluded_pair_views) {
    ReconstructOptions options;
    options.threads = 1;
    options.occluders = (dir / file).string();
    options.occluded_pair_views = occluded_pair_views;
    auto r = MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), options);
    const auto out = RunAll(*r, frames);
    EXPECT_EQ(out.size(), 3u);
    int n = 0;
    for (const auto& f : out) {
      EXPECT_LT(NearestDistance(f, other), 0.01) << file;  // the other bird as before
      n += NearestDistance(f, bird) < 0.02;
    }
    return n;
  };
  EXPECT_EQ(found("all.toml", 0), 0);  // no third view confirms: none
  EXPECT_EQ(found("all.toml", 2), 3);
  // Asking for more hidden views than there are: none.
  EXPECT_EQ(found("all.toml", static_cast<int>(seeing.size()) - 1), 0);
  EXPECT_EQ(found("one_open.toml", 2), 0);  // the open view vetoes
}

// The network fires on a perch: in every view a CNN mask of a 3 cm sphere inside a 5 cm
// perch (all on the perch's silhouette), beside a CNN mask of a bird away from it. With the
// perch given as an occluder and --occluder-mask-share 0.5 the perch's masks are left out;
// a motion mask there (something moving in front of the perch) is kept.
TEST(Pointcloud, CnnMasksOnAnOccludersSilhouetteAreLeftOut) {
  const Rig rig = TestRig();
  const Eigen::Vector3d on_perch = kBirds[0], bird = kBirds[1];
  testing::TempDir dir;
  Occluders perch;
  perch.capsules.push_back(
      {on_perch - Eigen::Vector3d(0.2, 0, 0), on_perch + Eigen::Vector3d(0.2, 0, 0), 0.05});
  WriteOccluders(dir / "perch.toml", perch);
  const auto frames_of = [&](InstanceMask::Source perch_source) {
    std::vector<DetectionFrame> frames;
    for (long f = 0; f < 3; ++f) {
      DetectionFrame frame = SphereFrame(rig, f, {on_perch}, 0.03);
      const DetectionFrame birds = SphereFrame(rig, f, {bird}, kRadius);
      for (std::size_t v = 0; v < rig.size(); ++v) {
        for (auto& m : frame.views[v]) m.source = perch_source;
        for (auto m : birds.views[v]) {
          m.source = InstanceMask::kCnn;
          frame.views[v].push_back(std::move(m));
        }
      }
      frames.push_back(std::move(frame));
    }
    return frames;
  };
  ReconstructOptions options;
  options.threads = 1;
  options.occluders = (dir / "perch.toml").string();
  long perch_masks = 0;  // the perch's CNN masks, every view and frame
  for (const auto& f : frames_of(InstanceMask::kCnn)) {
    for (const auto& view : f.views) perch_masks += static_cast<long>(view.size()) - 1;
  }
  ASSERT_GE(perch_masks, 3 * 5);  // at least five views see the perch
  long left_out = -1;
  const auto run = [&](double share, InstanceMask::Source source) {
    options.occluder_mask_share = share;
    auto r = MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), options);
    const auto out = RunAll(*r, frames_of(source));
    EXPECT_EQ(out.size(), 3u);
    left_out = r->cnn_masks_on_occluders();
    return out;
  };
  for (const auto& f : run(0, InstanceMask::kCnn)) {  // off: the perch is a candidate
    EXPECT_LT(NearestDistance(f, on_perch), 0.02);
    EXPECT_LT(NearestDistance(f, bird), 0.01);
  }
  EXPECT_EQ(left_out, 0);
  for (const auto& f : run(0.5, InstanceMask::kCnn)) {
    EXPECT_EQ(CandidateNear(f, on_perch), nullptr);
    EXPECT_LT(NearestDistance(f, bird), 0.01);  // the bird's masks are off the silhouette
    EXPECT_EQ(f.candidates.size(), 1u);
  }
  EXPECT_EQ(left_out, perch_masks);  // each of the perch's masks, none of the bird's
  for (const auto& f : run(0.5, InstanceMask::kMotion)) {
    EXPECT_LT(NearestDistance(f, on_perch), 0.02);
    EXPECT_LT(NearestDistance(f, bird), 0.01);
  }
  EXPECT_EQ(left_out, 0);
  // Without an occluders file the share does nothing.
  options.occluders.clear();
  for (const auto& f : run(0.5, InstanceMask::kCnn)) EXPECT_LT(NearestDistance(f, on_perch), 0.02);
  EXPECT_EQ(left_out, 0);
}

// --few-view-samples: a bird that only three views see gets more pixels p per mask pair
// (a denser cloud); a bird that five or more views see is reconstructed exactly as without it.
TEST(Pointcloud, FewViewSamplesThickenOnlyTheCloudsOfBirdsThreeViewsSee) {
  const Rig rig = TestRig();
  const auto seeing = [&](const Eigen::Vector3d& x) {
    int n = 0;
    for (const Camera& c : rig.cameras()) n += c.Sees(x);
    return n;
  };
  // The first place on a 10 cm grid inside the box (20 cm from its faces) that exactly three
  // views see, with its 12 cm neighbourhood seen by the same three.
  std::optional<Eigen::Vector3d> few;
  for (double x = 0.2; x < 5.8 && !few; x += 0.1) {
    for (double y = 0.2; y < 2.2 && !few; y += 0.1) {
      for (double z = 0.2; z < 2.2 && !few; z += 0.1) {
        const Eigen::Vector3d p(x, y, z);
        bool steady = seeing(p) == 3;
        for (int axis = 0; axis < 3 && steady; ++axis) {
          for (const double d : {-0.12, 0.12}) {
            steady = steady && seeing(p + d * Eigen::Vector3d::Unit(axis)) == 3;
          }
        }
        if (steady) few = p;
      }
    }
  }
  ASSERT_TRUE(few.has_value());
  const Eigen::Vector3d many = kBirds[0];
  ASSERT_GE(seeing(many), 5);
  std::vector<DetectionFrame> frames;
  for (long f = 0; f < 3; ++f) frames.push_back(SphereFrame(rig, f, {*few, many}, kRadius));
  ReconstructOptions options;
  options.threads = 1;
  const auto run = [&](int few_view_samples) {
    options.few_view_samples = few_view_samples;
    auto r = MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), options);
    return RunAll(*r, frames);
  };
  const auto plain = run(0), thick = run(3 * options.max_samples_per_mask);
  ASSERT_EQ(plain.size(), 3u);
  ASSERT_EQ(thick.size(), 3u);
  for (std::size_t k = 0; k < plain.size(); ++k) {
    const Candidate* a = CandidateNear(plain[k], *few);
    const Candidate* b = CandidateNear(thick[k], *few);
    ASSERT_NE(b, nullptr);
    EXPECT_LT(NearestDistance(thick[k], *few), 0.02);
    // Three times the p: measured 1.8x the points (99 -> 178; the 480x300 rig's small masks
    // run out of pixels p, and the strong-pair rule trims the extra points' fringe).
    EXPECT_GT(b->n_points, 3 * (a ? a->n_points : 0) / 2);
    ASSERT_NE(CandidateNear(plain[k], many), nullptr);
    EXPECT_EQ(*CandidateNear(thick[k], many), *CandidateNear(plain[k], many));
  }
}

// The radix order is std::sort's order of (value, index) pairs: ties by index, -0 equal to
// +0, both signs, values that share their high bytes (as one mask's azimuths do) and values
// that do not, sizes around the 256 of a digit.
TEST(SortedOrder, SameAsSortingThePairs) {
  std::mt19937 rng(7);
  reconstruct_internal::SortScratch scratch;
  std::vector<int> order;
  for (int n : {0, 1, 2, 3, 17, 255, 256, 257, 1000, 4000}) {
    for (int kind = 0; kind < 4; ++kind) {
      std::vector<double> values(n);
      for (double& v : values) {
        switch (kind) {
          case 0: v = std::uniform_real_distribution<double>(-3.2, 3.2)(rng); break;
          case 1: v = 1e-3 * std::uniform_real_distribution<double>(-1, 1)(rng); break;
          case 2: v = 0.5 + 1e-9 * std::uniform_int_distribution<int>(0, 20)(rng); break;
          default: {  // few distinct values, zeros of both signs among them
            const double choices[] = {-0.0, 0.0, -1.5, 2.25, -1e-300, 1e300, 0.0, -0.0};
            v = choices[std::uniform_int_distribution<int>(0, 7)(rng)];
          }
        }
      }
      std::vector<std::pair<double, int>> pairs;
      for (int k = 0; k < n; ++k) pairs.emplace_back(values[k], k);
      std::sort(pairs.begin(), pairs.end());
      reconstruct_internal::SortedOrder(values, &order, &scratch);
      ASSERT_EQ(order.size(), static_cast<std::size_t>(n));
      for (int k = 0; k < n; ++k) {
        ASSERT_EQ(order[k], pairs[k].second) << "n " << n << " kind " << kind << " at " << k;
      }
    }
  }
}

TEST(AssignToNearestPart, NoiseAndSmallPartsJoinTheNearestLargePart) {
  // Two parts of 25 points on a line, 10 cm apart, a part of 3 points and noise between them.
  std::vector<Eigen::Vector3f> points;
  std::vector<int> parts;
  for (int k = 0; k < 25; ++k) {
    points.emplace_back(0.001f * k, 0, 0);
    parts.push_back(0);
    points.emplace_back(0.1f + 0.001f * k, 0, 0);
    parts.push_back(1);
  }
  const std::vector<std::pair<float, int>> others = {
      {0.03f, -1}, {0.06f, -1}, {0.09f, 2}, {0.095f, 2}, {0.097f, 2}, {-0.2f, -1}, {0.5f, -1}};
  for (const auto& [x, label] : others) {
    points.emplace_back(x, 0.01f, 0);
    parts.push_back(label);
  }
  std::vector<int> out = parts;
  reconstruct_internal::AssignToNearestPart(points, 20, &out);
  ASSERT_EQ(out.size(), parts.size());
  for (std::size_t k = 0; k < 50; ++k) EXPECT_EQ(out[k], parts[k]) << k;  // large parts stay
  // 0.03 is 6 mm from part 0's last point (0.024), 0.06 is 36 mm from it and 40 mm from part
  // 1's first (0.1): both part 0; the small part's points and 0.5 join part 1; -0.2, part 0.
  const std::vector<int> expected = {0, 0, 1, 1, 1, 0, 1};
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(out[50 + k], expected[k]) << "x " << others[k].first;
  }
  // Without a part of min_points, nothing changes.
  std::vector<int> unchanged = parts;
  reconstruct_internal::AssignToNearestPart(points, 26, &unchanged);
  EXPECT_EQ(unchanged, parts);
}

TEST(HalveAlongPrincipalAxis, CutsTwoTouchingBlobsApart) {
  // Two birds' clouds side by side along a diagonal of the xy plane, touching: 60 points
  // spread over 0.12 m around each of two centres 0.16 m apart, the bridge between them as
  // dense as the rest (a row with no density valley), and a little spread across the axis.
  const Eigen::Vector3f axis = Eigen::Vector3f(1, 1, 0).normalized();
  const Eigen::Vector3f across = Eigen::Vector3f(-1, 1, 0).normalized();
  std::vector<Eigen::Vector3f> points;
  std::vector<int> truth;
  for (int bird = 0; bird < 2; ++bird) {
    const int n = bird == 0 ? 60 : 45;  // unequal halves
    for (int k = 0; k < n; ++k) {
      const float t = 0.16f * bird - 0.06f + 0.12f * k / (n - 1);
      points.push_back(Eigen::Vector3f(2, 1, 1.5f) + t * axis + 0.01f * ((k % 5) - 2) * across +
                       Eigen::Vector3f(0, 0, 0.005f * (k % 3)));
      truth.push_back(bird);
    }
  }
  std::vector<int> parts;
  ASSERT_TRUE(reconstruct_internal::HalveAlongPrincipalAxis(points, 20, &parts));
  ASSERT_EQ(parts.size(), points.size());
  // The cut falls in the 4 cm where the two spreads overlap: every point farther than 2 cm
  // from the midpoint goes with its own bird (halves labelled either way round).
  const int flip = parts[0] == truth[0] ? 0 : 1;
  const Eigen::Vector3f mid = Eigen::Vector3f(2, 1, 1.5f) + 0.08f * axis;
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (std::abs((points[k] - mid).dot(axis)) < 0.02f) continue;
    EXPECT_EQ(parts[k] ^ flip, truth[k]) << k;
  }
  // Each half needs min_points: 53 cannot be had on both sides of 105 points.
  EXPECT_FALSE(reconstruct_internal::HalveAlongPrincipalAxis(points, 53, &parts));
  EXPECT_TRUE(reconstruct_internal::HalveAlongPrincipalAxis(points, 52, &parts));
}

TEST(ViewsParted, CountsTheViewsWhoseMainMasksDiffer) {
  using reconstruct_internal::PointSource;
  // Points 0-3 in part 0 and 4-7 in part 1 of a cluster of 4 views. View 0: mask 0 against
  // mask 1 (parted). View 1: mask 2 for both (not parted). View 2: mask 3 mostly in part 0,
  // mask 4 in part 1 (parted). View 3: only part 1 has points there (not compared).
  const auto src = [](int va, int ma, int vb, int mb) {
    PointSource s;
    s.view_a = static_cast<std::uint8_t>(va);
    s.mask_a = static_cast<std::uint16_t>(ma);
    s.view_b = static_cast<std::uint8_t>(vb);
    s.mask_b = static_cast<std::uint16_t>(mb);
    return s;
  };
  const std::vector<PointSource> sources = {
      src(0, 0, 1, 2), src(0, 0, 1, 2), src(0, 0, 2, 3), src(0, 0, 2, 3),  // part 0
      src(0, 1, 1, 2), src(0, 1, 2, 4), src(0, 1, 2, 4), src(1, 2, 3, 5),  // part 1
      src(2, 3, 1, 2)};  // not a member
  const std::vector<int> members = {0, 1, 2, 3, 4, 5, 6, 7};
  const std::vector<int> parts = {0, 0, 0, 0, 1, 1, 1, 1};
  EXPECT_EQ(reconstruct_internal::ViewsParted(members, parts, sources, 4), 2);
  // The same masks on both sides everywhere: none.
  const std::vector<int> same = {0, 1, 4, 5};
  EXPECT_EQ(reconstruct_internal::ViewsParted(same, {0, 0, 1, 1},
                                              {src(0, 0, 1, 2), src(0, 0, 1, 2), src(0, 0, 1, 2),
                                               src(0, 0, 1, 2), src(0, 0, 1, 2), src(0, 0, 1, 2)},
                                              2),
            0);
}

TEST(Pointcloud, ASplitKeepsTheSparsePointsOfTheCluster) {
  // Two birds 10 cm apart (1 cm between the spheres), sampled thinly (8 pixels p per mask
  // pair, not 24): their clouds join at DBSCAN's eps into one wider than split_extent, and
  // the split's half eps leaves much of each thin cloud as noise (measured: 480 noise points
  // over the three frames shaved, 138 with the partition, those the mask rules leave out;
  // the middle frame's candidates 0.051 and 0.050 m from the birds shaved, 0.037 and 0.021 m
  // with the partition).
  const std::vector<Eigen::Vector3d> pair = {{3.0, 1.2, 1.5}, {3.10, 1.2, 1.5}};
  std::vector<DetectionFrame> frames;
  for (long f = 0; f < 3; ++f) frames.push_back(SphereFrame(rig_for_pairs(), f, pair, kRadius));
  ReconstructOptions options;
  options.threads = 1;
  options.max_samples_per_mask = 8;
  // Fewer than three of the rig's views see the two birds as two masks: the split by masks at
  // two views (the default until 2026-12-22) parts what the partition leaves of them.
  options.mask_split_views = 2;
  const auto run = [&](bool shave, long* noise) {
    options.split_shave = shave;
    auto r = MakeReconstructor(ReconstructMethod::kPointcloud, rig_for_pairs(),
                               CamerasOf(rig_for_pairs()), options);
    *noise = 0;
    r->SetPointsCallback([&](const FramePoints& p) {
      for (int l : p.labels) *noise += l < 0;
    });
    return RunAll(*r, frames);
  };
  long noise_partition = 0, noise_shaved = 0;
  const auto partition = run(false, &noise_partition);
  const auto shaved = run(true, &noise_shaved);
  ASSERT_EQ(partition.size(), 3u);
  ASSERT_EQ(shaved.size(), 3u);
  EXPECT_LT(noise_partition, noise_shaved / 2);
  for (std::size_t k = 0; k < partition.size(); ++k) {
    ASSERT_EQ(partition[k].candidates.size(), 2u) << "frame " << k;
    int n_partition = 0, n_shaved = 0;
    for (const auto& c : partition[k].candidates) n_partition += c.n_points;
    for (const auto& c : shaved[k].candidates) n_shaved += c.n_points;
    EXPECT_GT(n_partition, n_shaved);
    for (const auto& b : pair) EXPECT_LT(NearestDistance(partition[k], b), 0.045) << b.transpose();
  }
  std::printf("split of thin clouds: %ld noise points partitioned, %ld shaved\n",
              noise_partition, noise_shaved);
}

TEST(Pointcloud, WeakPointsApartAddOnlyBirdsWithoutAStrongCloud) {
  // Two birds on a perch; the detector missed the second in two of the views that see it
  // (every point of it is vetoed twice: weak).
  const Rig rig = TestRig();
  for (const double gap : {0.25, 0.12}) {
    const std::vector<Eigen::Vector3d> pair = {kBirds[0] + Eigen::Vector3d(gap, 0, 0), kBirds[0]};
    const std::vector<DetectionFrame> frames = MissedInTwoViews(rig, pair[0], pair[1]);
    ReconstructOptions options;
    options.threads = 1;
    options.weak_max_vetoes = 2;
    options.weak_joint = false;  // the default
    auto r = MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), options);
    for (const auto& f : RunAll(*r, frames)) {
      const Candidate* first = nullptr;
      const Candidate* second = nullptr;
      for (const auto& c : f.candidates) {
        const bool near_first =
            (c.position_in_world - pair[0]).norm() < (c.position_in_world - pair[1]).norm();
        const Candidate*& nearest = near_first ? first : second;
        ASSERT_EQ(nearest, nullptr) << "gap " << gap << ": two candidates on one bird";
        nearest = &c;
      }
      // The strongly seen bird: strong points only, whatever its neighbour.
      ASSERT_NE(first, nullptr);
      EXPECT_EQ(first->weak_points, 0);
      if (gap > 0.2) {
        // Clouds apart: the weakly seen bird is a candidate of weak points only.
        ASSERT_NE(second, nullptr);
        EXPECT_LT((first->position_in_world - pair[0]).norm(), 0.02);
        EXPECT_LT((second->position_in_world - pair[1]).norm(), 0.02);
        EXPECT_EQ(second->weak_points, second->n_points);
      } else {
        // Clouds that touch: the weak cloud is taken for the first bird's fringe and dropped
        // (the price of the rule, docs/reconstruct.md), and nothing bridges the two.
        EXPECT_EQ(second, nullptr);
        EXPECT_LT((first->position_in_world - pair[0]).norm(), 0.04);
      }
    }
  }
}

// Exact masks of a shadow: the pixels whose ray meets the floor (z = 0) within `radius` of
// `centre` (a flat disc lying on the floor), added to `frame`'s views.
void AddFloorDisc(const Rig& rig, const Eigen::Vector2d& centre, double radius,
                  DetectionFrame* frame) {
  for (std::size_t v = 0; v < rig.size(); ++v) {
    InstanceMask mask =
        RayMask(rig.cameras()[v], static_cast<long>(v), frame->frame, [&](const auto& ray) {
          if (!(ray.direction.z() < 0)) return false;
          const double t = -ray.origin.z() / ray.direction.z();
          const Eigen::Vector3d x = ray.origin + t * ray.direction;
          return (x.head<2>() - centre).norm() <= radius;
        });
    if (!mask.runs.empty()) frame->views[v].push_back(std::move(mask));
  }
}

// A shadow on the floor (a flat disc 12 cm across), a bird sitting on the floor beside it
// (a sphere touching the floor) and one in flight: the shadow's masks triangulate onto the
// floor and make a candidate there; with --surface-margin 0.03 that candidate goes, for both
// methods, and the two birds stay.
TEST(Reconstruct, SurfaceMarginDropsAShadowOnTheFloorNotABirdOnIt) {
  const Rig rig = TestRig();
  const Eigen::Vector3d shadow(2.0, 1.0, 0.0), on_floor(4.0, 1.4, kRadius);
  const Eigen::Vector3d flying(3.0, 1.2, 1.5);
  std::vector<DetectionFrame> frames;
  for (long f = 0; f < 3; ++f) {
    frames.push_back(SphereFrame(rig, f, {on_floor, flying}, kRadius));
    AddFloorDisc(rig, shadow.head<2>(), 0.06, &frames.back());
  }
  for (const auto method : {ReconstructMethod::kPointcloud, ReconstructMethod::kStereo}) {
    SCOPED_TRACE(ToString(method));
    for (const double margin : {0.0, 0.03}) {
      SCOPED_TRACE(margin);
      ReconstructOptions options;
      options.threads = 1;
      options.surface_margin = margin;
      auto r = MakeReconstructor(method, rig, CamerasOf(rig), options);
      const auto out = RunAll(*r, frames);
      ASSERT_EQ(out.size(), 3u);
      const CandidateFrame& f = out[1];
      EXPECT_LT(NearestDistance(f, flying), 0.02);
      EXPECT_LT(NearestDistance(f, on_floor), 0.03);
      if (margin == 0) {
        ASSERT_EQ(f.candidates.size(), 3u);
        EXPECT_LT(NearestDistance(f, shadow), 0.03);
      } else {
        EXPECT_EQ(f.candidates.size(), 2u);
        EXPECT_GT(NearestDistance(f, shadow), 1.0);
      }
    }
  }
}

TEST(GrownVolume, SurfaceDistanceInsideAndOutside) {
  ReconstructOptions options;  // 6 x 2.4 x 2.4 m, margin 0.1
  options.surface_margin = 0.03;
  const reconstruct_internal::GrownVolume volume(options);
  EXPECT_NEAR(volume.SurfaceDistance({3, 1.2, 0.02}), 0.02, 1e-12);   // above the floor
  EXPECT_NEAR(volume.SurfaceDistance({5.95, 1.2, 1}), 0.05, 1e-12);   // before a wall
  EXPECT_NEAR(volume.SurfaceDistance({3, 2.44, 1}), 0.04, 1e-12);     // behind a wall
  EXPECT_NEAR(volume.SurfaceDistance({6.03, 2.44, 1}), 0.05, 1e-12);  // past an edge
  EXPECT_FALSE(volume.Contains({3, 1.2, 0.02}));
  EXPECT_TRUE(volume.Contains({3, 1.2, 0.04}));
  EXPECT_TRUE(volume.Contains({3, 2.44, 1}));   // within the volume margin, 4 cm past the wall
  EXPECT_FALSE(volume.Contains({3, 2.42, 1}));  // 2 cm past it: on the wall, a shadow's place
  EXPECT_FALSE(volume.Contains({3, 2.6, 1}));   // past the volume margin
  options.surface_margin = 0;
  EXPECT_TRUE(reconstruct_internal::GrownVolume(options).Contains({3, 1.2, 0.001}));
}

TEST(Reconstruct, BadInputNamesTheProblem) {
  const Rig rig = TestRig();
  auto cams = CamerasOf(rig);
  cams.push_back({"cam9", 480, 300});
  EXPECT_NE(testing::ErrorOf([&] { MakeReconstructor(ReconstructMethod::kStereo, rig, cams, {}); })
                .find("camera 'cam9' of the detections is not in the calibration"),
            std::string::npos);
  cams.pop_back();
  cams[1].width = 960;
  EXPECT_NE(testing::ErrorOf([&] { MakeReconstructor(ReconstructMethod::kStereo, rig, cams, {}); })
                .find("camera 'cam1': the detections are 960x300"),
            std::string::npos);
  ReconstructOptions bad;
  bad.eps_epi = std::nan("");
  EXPECT_NE(testing::ErrorOf([&] {
              MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), bad);
            }).find("--eps-epi is nan"),
            std::string::npos);
  bad = {};
  bad.volume = {0, 0, 0, 6, 2.4};
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("--volume has 5 numbers"), std::string::npos);
  bad.volume = {0, 0, 3, 6, 2.4, 2.4};
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("axis z"), std::string::npos);
  EXPECT_NE(testing::ErrorOf([] { ParseReconstructMethod("voxels"); }).find("pointcloud or stereo"),
            std::string::npos);
  bad = {};
  bad.surface_margin = -0.01;
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("--surface-margin is -0.01"),
            std::string::npos);
  bad = {};
  bad.own_share = 0;
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("--own-share is 0; expected in (0, 1]"),
            std::string::npos);
  bad = {};
  bad.pair_share = 1.5;
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("--pair-share is 1.5"), std::string::npos);
  bad = {};
  bad.mask_merge_distance = std::nan("");
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("--mask-merge-distance is nan"),
            std::string::npos);
  bad = {};
  bad.min_own_views = -1;
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("--min-own-views is -1"), std::string::npos);
  bad = {};
  bad.mask_split_views = -2;
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("--mask-split-views is -2"), std::string::npos);
  bad = {};
  bad.weak_max_vetoes = -1;
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("--weak-max-vetoes is -1"),
            std::string::npos);
  bad.max_vetoes = 2;
  bad.weak_max_vetoes = 1;
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("at least --max-vetoes (2)"),
            std::string::npos);
  bad = {};
  bad.occluder_margin = -0.01;
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("--occluder-margin is -0.01"),
            std::string::npos);
  bad = {};
  bad.occluder_mask_share = 1.5;
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("--occluder-mask-share is 1.5"),
            std::string::npos);
  bad = {};
  bad.halve_extent = -0.1;
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("--halve-extent is -0.1"),
            std::string::npos);
  bad = {};
  bad.halve_floor = -1;
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("--halve-floor is -1"),
            std::string::npos);
  bad = {};
  bad.halve_mask_views = -1;
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("--halve-mask-views is -1"),
            std::string::npos);
  bad = {};
  bad.occluded_pair_views = -1;
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("--occluded-pair-views is -1"),
            std::string::npos);
  bad.occluded_pair_views = 2;
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); }).find("--occluded-pair-views 2 needs"),
            std::string::npos);
  bad.occluded_pair_views = 0;
  bad.occluders = "/nonexistent/occluders.toml";
  EXPECT_NE(testing::ErrorOf([&] { bad.Check(); })
                .find("--occluders /nonexistent/occluders.toml: file does not exist"),
            std::string::npos);
  testing::TempDir dir;
  {
    std::ofstream f(dir / "bad.toml");
    f << "[[capsule]]\na = [0, 0, 0]\nb = [0, 0, 1]\nradius = -1\n";
  }
  bad.occluders = (dir / "bad.toml").string();
  EXPECT_NE(testing::ErrorOf([&] {
              MakeReconstructor(ReconstructMethod::kPointcloud, rig, CamerasOf(rig), bad);
            }).find("bad.toml: [[capsule]] #0: 'radius' must be a positive number"),
            std::string::npos);
}

}  // namespace
}  // namespace aviary
