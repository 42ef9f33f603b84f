// The reconstruction stage (DESIGN §4 reconstruct; docs/reconstruct.md): per frame, the
// instance masks of every view -> 3D candidates (candidates.h). Two methods share one
// streaming interface, so that a recording is never held in memory and a pipeline
// (detect -> reconstruct -> track) can push frames as they come:
//
//   auto r = MakeReconstructor(ReconstructMethod::kPointcloud, rig, detections.cameras(), opt);
//   while (reader.Read(&frame))
//     if (auto out = r->Push(frame)) tracker.Add(*out);
//   for (auto& out : r->Flush()) tracker.Add(out);
//
// Push() returns at most one CandidateFrame: the pointcloud method answers one frame late
// (its ghost filter needs the next frame), the stereo method at once. Flush() returns what
// is still held, in frame order. Every frame pushed comes out exactly once, in order, with
// its own frame index (an empty candidate list when nothing was found). The output depends
// only on the inputs and options, never on the number of threads.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "aviary/detect/masks.h"
#include "aviary/geometry/rig.h"
#include "aviary/reconstruct/candidates.h"
#include "aviary/reconstruct/dbscan.h"

namespace aviary {

enum class ReconstructMethod { kPointcloud, kStereo };
const char* ToString(ReconstructMethod method);
ReconstructMethod ParseReconstructMethod(const std::string& name);  // InputError otherwise

// Every default with its reason is in docs/reconstruct.md.
struct ReconstructOptions {
  // The aviary box, world metres (xmin, ymin, zmin, xmax, ymax, zmax): the reference
  // aviary is 6 x 2.4 x 2.4 m with the origin at a floor corner (DESIGN §2).
  std::vector<double> volume{0, 0, 0, 6, 2.4, 2.4};
  double volume_margin = 0.1;  // metres added on every side of `volume`
  // Points within this distance (m) of the box's faces are dropped (both methods): the
  // shadows that birds and perches cast on the floor and the walls triangulate onto them,
  // while a bird on the floor or the mesh has its body centre 4-6 cm off it. 0: off.
  // docs/reconstruct.md "Surface margin".
  double surface_margin = 0.03;
  // Shadow masks (aviary detect's default) that touch a motion mask of their view are merged
  // into it before reconstruction (JoinShadowMasks, within 2 pixels), so that the 3D stage
  // sees a bird whole, as without shadow detection; true keeps them apart (measurement).
  bool separate_shadows = false;
  // The trifocal check: a third view that sees a point confirms it when the point projects
  // onto an active pixel, and vetoes it otherwise. A point needs this many confirmations and
  // at most `max_vetoes` vetoes (occluders and missed detections make a few vetoes normal).
  int min_confirming_views = 1;
  int max_vetoes = 1;
  // Each veto must be outweighed by this many more confirmations (pointcloud; 0: vetoes
  // only count against max_vetoes).
  int confirmations_per_veto = 1;
  // Pointcloud: a third view whose pixel is inactive but within this many pixels of an
  // active one abstains instead of vetoing (a perch or pole cutting the bird's mask; 0: off).
  int veto_margin = 0;
  // Pointcloud: an occluders file (docs/formats.md "Occluders": the aviary's poles, perches
  // and trays; `aviary simulate` writes DATASET/occluders.toml). A third view whose line of
  // sight to a point enters one of them (grown by occluder_margin) more than
  // occluder_margin before the point abstains instead of vetoing: the pole hides the bird
  // there, the detector's silence is no evidence. Empty: no occluders (every inactive view
  // vetoes). docs/reconstruct.md "Occluders".
  std::string occluders;
  double occluder_margin = 0.02;  // metres
  // With occluders: a CNN mask with at least this share of its pixels on the occluders'
  // silhouette (not grown) in its view is left out of the reconstruction: the network takes
  // perches, poles' feet and trays for birds, and their masks, seen by several views, make
  // ghosts that the occluders' abstaining views no longer veto. A bird sitting on a perch
  // overlaps the perch's silhouette by less (measured on two scenes' CNN masks: at 0.7, 3 of
  // 1167 masks on birds against 1019 of 3124 on none). 0: off. docs/reconstruct.md
  // "Occluders".
  double occluder_mask_share = 0.7;
  // With occluders: a point that no third view confirms or vetoes is kept when at least this
  // many of the views that see it abstain because an occluder hides it from them: a bird
  // behind poles in all views but two has no third view to confirm it. 0: off (every point
  // needs min_confirming_views). Off by default: the ghosts more than double, and they sit
  // still (docs/reconstruct.md "Pairs no third view can check").
  int occluded_pair_views = 0;
  // Pointcloud, weak points: a point that fails the check above but has min_confirming_views
  // confirmations and at most this many vetoes (no extra confirmation per veto) is kept as a
  // *weak* point; a candidate counts its weak points (Candidate::weak_points) and the tracker
  // can drop tracks made mostly of them (--max-weak-share). A bird that the detector missed in
  // two of the views that see it is vetoed twice: its points are weak, not lost; crossings of
  // two birds' rays are weak too, and make tracks of weak points only. 0: off (every point
  // must pass the check). docs/reconstruct.md "Weak points". Off by default: 2 is the largest
  // WILD gain of the best setting on the 5-minute scene with good masks (docs/pipeline.md),
  // but with poorer ones (the demo's model) it makes six times the ghosts.
  int weak_max_vetoes = 0;
  // Pointcloud, weak points: clustered together with the strong points, as before
  // 2026-12-18. By default (false) they are clustered apart from the strong points and a weak
  // cluster that comes within dbscan.eps of a strong cluster (the weakly seen fringe of a
  // bird the strong points have) is dropped, so that weak points add candidates only where no
  // bird has a strong cloud; clustered together, weak points can bridge two birds' clouds
  // into one and move a strong candidate. docs/reconstruct.md "Weak points apart".
  bool weak_joint = false;
  // Pointcloud method.
  double eps_epi = 1.0;         // pixels (undistorted) from p's epipolar line in view j
  int max_samples_per_mask = 24;  // pixels p of a mask tried per mask pair (a regular subsample)
  // The same for a mask pair whose centre rays cross, inside the volume, where at most three
  // views see (their bird has three pairs of masks to make its cloud); <= max_samples_per_mask:
  // off.
  int few_view_samples = 0;
  int max_matches_per_pixel = 2;  // pixels q kept per p, evenly spaced along its epipolar line
  double ghost_radius = 0.05;   // rho: metres to the nearest point of the previous/next frame
  DbscanOptions dbscan{0.03, 6};  // eps (m), min_samples
  int min_cluster_points = 20;  // smaller clusters are dropped (fragments at a cloud's edge)
  double split_extent = 0.22;   // metres: a wider cluster is clustered again, finer
  int split_depth = 2;          // how many times (0: never)
  // A cluster still longer than this (m) on some axis after the finer clusterings is cut in
  // two along its principal axis where the halves are tightest, each half needing
  // min_cluster_points (up to split_depth times, at least once): two perched birds whose
  // clouds touch, which no density threshold separates. 0: off. docs/reconstruct.md
  // "Halving long clusters".
  double halve_extent = 0;
  // With halve_extent: the cut must also part masks in at least this many views (the two
  // halves' points mostly from different masks there); 0: any cut.
  int halve_mask_views = 0;
  // With halve_extent: clusters with a point within this (m) of the floor (volume's zmin)
  // are not cut (a bird on the floor and its shadow's cloud lie side by side); 0: off.
  double halve_floor = 0;
  // The split as before 2026-12-21: the points the finer clustering leaves as noise or in
  // parts below min_cluster_points are dropped. By default (false) the split partitions the
  // cluster: each such point joins the part holding its nearest point (docs/reconstruct.md
  // "The split as a partition").
  bool split_shave = false;
  // Per camera pair, a mask pair's points must be at least this share of the most either
  // mask shares with any mask of the other view (crossing rays of two birds give few; 0: off).
  double pair_share = 0.5;
  // Every point knows the two masks it came from. A cluster is split by one view's masks
  // when this many views see its parts as different masks (0: never). 3 since 2026-12-22
  // (2 before): at 2 a bird whose cloud the network's masks cut differently in two views
  // comes out as two candidates, a duplicate; at 3, on seven scenes and two segmenters, the
  // duplicates fall by 14-57% and the tracks gain (MOTA +0.004 to +0.024) for a few more
  // merges (docs/reconstruct.md "Duplicates").
  int mask_split_views = 3;
  // Clusters whose means are this near (m) are merged unless mask_split_views views see
  // them as different masks: pieces of one bird's cloud (0: never).
  double mask_merge_distance = 0.25;
  // A cluster is kept when, in at least this many views, it holds the most points of some
  // mask (it "owns" the mask); crossings of two birds' rays and fragments own none (0: off).
  int min_own_views = 2;
  // A cluster owns a mask when it holds at least this share of the points of the mask's
  // largest cluster (1: only the largest; below 1 a mask over two birds that overlap in the
  // view can be owned by both).
  double own_share = 0.5;
  // After the ownership rule, a cluster is dropped when a larger one gives the same most used
  // mask in at least this many of the views where both have points and a different one in at
  // most one (DropCrossings): a bird's rays meeting another mask's beside its own cloud, or a
  // piece of its cloud. 0: off. docs/reconstruct.md "Crossings".
  int crossing_shared_views = 2;
  // Pointcloud: drop a cluster with points in at least this many views whose most used mask
  // in each is a larger cluster's most used mask there (DropExplained): one ray of each of
  // several birds meeting where no bird is, which the crossing rule keeps (no one larger
  // cluster shares two of its views). 0: off. docs/reconstruct.md "Explained masks".
  int explained_views = 2;
  // Stereo method.
  double stereo_eps_epi = 4.0;       // pixels between a centroid and the other's epipolar line
  double stereo_max_reprojection = 6.0;  // pixels: a third view's centroid confirms within this
  int threads = 0;  // camera pairs in parallel within a frame (0: TBB's default; 1: serial)
  void Check() const;  // InputError naming the option
};

// The raw cloud of one frame (after the ghost filter) with the DBSCAN label of every point
// (-1: noise); for `aviary reconstruct --dump-points`.
struct FramePoints {
  frame_t frame;
  std::vector<Eigen::Vector3f> points;
  std::vector<int> labels;
};

class Reconstructor {
 public:
  virtual ~Reconstructor() = default;
  // `frame.views` must hold one list per camera given to MakeReconstructor, in that order,
  // and frames must come in strictly increasing order (AVIARY_CHECK: a caller bug).
  virtual std::optional<CandidateFrame> Push(const DetectionFrame& frame) = 0;
  // The frames still held (none for stereo); the reconstructor may then be reused.
  virtual std::vector<CandidateFrame> Flush() = 0;
  // CNN masks left out so far because they lie on the occluders' silhouette
  // (ReconstructOptions::occluder_mask_share; 0 for stereo), over every view and frame.
  virtual long cnn_masks_on_occluders() const { return 0; }
  // Called with the filtered, labelled cloud of every frame it outputs (pointcloud only).
  virtual void SetPointsCallback(std::function<void(const FramePoints&)> callback) {
    points_callback_ = std::move(callback);
  }

 protected:
  std::function<void(const FramePoints&)> points_callback_;
};

// Whether `method` with `options` can give candidates weak points (the pointcloud method with
// weak_max_vetoes > 0): the candidates file then has its weak_points column.
bool MakesWeakPoints(ReconstructMethod method, const ReconstructOptions& options);

// `cameras` are those of the detections, in their order; each is found in `rig` by name
// (InputError naming the first one the calibration lacks, or one whose image size differs).
std::unique_ptr<Reconstructor> MakeReconstructor(ReconstructMethod method, const Rig& rig,
                                                 const std::vector<DetectionCamera>& cameras,
                                                 const ReconstructOptions& options);

struct ReconstructSummary {
  long frames = 0;
  long candidates = 0;
  long cnn_masks_on_occluders = 0;  // Reconstructor::cnn_masks_on_occluders at the end
};

// Streams `detections` through a reconstructor into `out` (candidates.csv, written
// atomically). `progress(done, total)` after each frame read, when given (total: the
// frames of the file's range).
ReconstructSummary ReconstructDetections(const std::filesystem::path& detections, const Rig& rig,
                                         ReconstructMethod method,
                                         const ReconstructOptions& options,
                                         const std::filesystem::path& out,
                                         const std::function<void(long, long)>& progress = {},
                                         std::function<void(const FramePoints&)> points = {});

}  // namespace aviary
