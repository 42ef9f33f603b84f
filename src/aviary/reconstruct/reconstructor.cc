#include "aviary/reconstruct/reconstructor.h"

#include <cmath>
#include <fstream>

#include <spdlog/spdlog.h>

#include "aviary/reconstruct/methods.h"
#include "aviary/util/error.h"

namespace aviary {

const char* ToString(ReconstructMethod method) {
  return method == ReconstructMethod::kPointcloud ? "pointcloud" : "stereo";
}

ReconstructMethod ParseReconstructMethod(const std::string& name) {
  if (name == "pointcloud") return ReconstructMethod::kPointcloud;
  if (name == "stereo") return ReconstructMethod::kStereo;
  ThrowInput("--method {}: expected pointcloud or stereo", name);
}

void ReconstructOptions::Check() const {
  if (volume.size() != 6) {
    ThrowInput("--volume has {} numbers; expected 6: xmin,ymin,zmin,xmax,ymax,zmax", volume.size());
  }
  for (double v : volume) {
    if (!std::isfinite(v)) ThrowInput("--volume holds {}; expected finite numbers", v);
  }
  for (int a = 0; a < 3; ++a) {
    if (!(volume[a] < volume[a + 3])) {
      ThrowInput("--volume: min {} is not below max {} on axis {}", volume[a], volume[a + 3],
                 "xyz"[a]);
    }
  }
  const auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) ThrowInput("{} is {}; expected a finite number > 0", name, v);
  };
  if (!(volume_margin >= 0) || !std::isfinite(volume_margin)) {
    ThrowInput("--volume-margin is {}; expected >= 0", volume_margin);
  }
  if (!(surface_margin >= 0) || !std::isfinite(surface_margin)) {
    ThrowInput("--surface-margin is {}; expected a finite number >= 0", surface_margin);
  }
  positive(eps_epi, "--eps-epi");
  positive(ghost_radius, "--ghost-radius");
  positive(split_extent, "--split-extent");
  if (split_depth < 0) ThrowInput("--split-depth is {}; expected >= 0", split_depth);
  if (!(halve_extent >= 0 && halve_extent <= 10)) {
    ThrowInput("--halve-extent is {}; expected 0 (off) .. 10 m", halve_extent);
  }
  if (!(halve_floor >= 0 && halve_floor <= 10)) {
    ThrowInput("--halve-floor is {}; expected 0 (off) .. 10 m", halve_floor);
  }
  if (halve_mask_views < 0 || halve_mask_views > 64) {
    ThrowInput("--halve-mask-views is {}; expected 0..64", halve_mask_views);
  }
  if (mask_split_views < 0) ThrowInput("--mask-split-views is {}; expected >= 0", mask_split_views);
  if (!(own_share > 0 && own_share <= 1)) ThrowInput("--own-share is {}; expected in (0, 1]", own_share);
  if (!(mask_merge_distance >= 0) || !std::isfinite(mask_merge_distance)) {
    ThrowInput("--mask-merge-distance is {}; expected a finite number >= 0", mask_merge_distance);
  }
  if (!(pair_share >= 0 && pair_share <= 1)) ThrowInput("--pair-share is {}; expected in [0, 1]", pair_share);
  if (explained_views < 0 || explained_views > 255) {
    ThrowInput("--explained-views is {}; expected 0 (off) .. 255", explained_views);
  }
  if (crossing_shared_views < 0 || crossing_shared_views > 255) {
    ThrowInput("--crossing-shared-views is {}; expected 0 (off) .. 255", crossing_shared_views);
  }
  if (min_own_views < 0) ThrowInput("--min-own-views is {}; expected >= 0", min_own_views);
  positive(stereo_eps_epi, "--stereo-eps-epi");
  positive(stereo_max_reprojection, "--stereo-max-reprojection");
  if (min_confirming_views < 0) ThrowInput("--min-confirming-views is {}; expected >= 0", min_confirming_views);
  if (min_cluster_points < 1) ThrowInput("--min-cluster-points is {}; expected >= 1", min_cluster_points);
  if (confirmations_per_veto < 0) ThrowInput("--confirmations-per-veto is {}; expected >= 0", confirmations_per_veto);
  if (weak_max_vetoes < 0 || weak_max_vetoes > 64) {
    ThrowInput("--weak-max-vetoes is {}; expected 0..64", weak_max_vetoes);
  }
  if (weak_max_vetoes > 0 && weak_max_vetoes < max_vetoes) {
    ThrowInput("--weak-max-vetoes is {}; expected 0 (off) or at least --max-vetoes ({})",
               weak_max_vetoes, max_vetoes);
  }
  if (!(occluder_margin >= 0 && occluder_margin <= 1)) {
    ThrowInput("--occluder-margin is {}; expected 0..1 m", occluder_margin);
  }
  if (!(occluder_mask_share >= 0 && occluder_mask_share <= 1)) {
    ThrowInput("--occluder-mask-share is {}; expected 0 (off) .. 1", occluder_mask_share);
  }
  if (occluded_pair_views < 0 || occluded_pair_views > 64) {
    ThrowInput("--occluded-pair-views is {}; expected 0 (off) .. 64", occluded_pair_views);
  }
  if (occluded_pair_views > 0 && occluders.empty()) {
    ThrowInput("--occluded-pair-views {} needs --occluders (the views it counts are those an "
               "occluder hides the point from)", occluded_pair_views);
  }
  if (!occluders.empty() && !std::filesystem::is_regular_file(occluders)) {
    ThrowInput("--occluders {}: file does not exist", occluders);
  }
  if (veto_margin < 0 || veto_margin > 1000) ThrowInput("--veto-margin is {}; expected 0..1000 pixels", veto_margin);
  if (max_vetoes < 0) ThrowInput("--max-vetoes is {}; expected >= 0", max_vetoes);
  if (max_matches_per_pixel < 1) ThrowInput("--max-matches-per-pixel is {}; expected >= 1", max_matches_per_pixel);
  if (few_view_samples < 0 || few_view_samples > 100000) {
    ThrowInput("--few-view-samples is {}; expected 0 (off) .. 100000", few_view_samples);
  }
  if (max_samples_per_mask < 1) ThrowInput("--max-samples-per-mask is {}; expected >= 1", max_samples_per_mask);
  if (threads < 0) ThrowInput("--threads is {}; expected >= 0", threads);
  try {
    dbscan.Check();
  } catch (const InputError& e) {
    ThrowInput("--dbscan-eps / --dbscan-min-samples: {}", e.what());
  }
}

namespace {

// Merges each view's shadow masks into the motion masks they touch (JoinShadowMasks), then
// hands the frame to the method. Frames without shadow masks pass unchanged.
class ShadowJoiner : public Reconstructor {
 public:
  explicit ShadowJoiner(std::unique_ptr<Reconstructor> inner) : inner_(std::move(inner)) {}
  std::optional<CandidateFrame> Push(const DetectionFrame& frame) override {
    bool any = false;
    for (const auto& view : frame.views) {
      for (const auto& mask : view) any = any || mask.source == InstanceMask::kShadow;
    }
    if (!any) return inner_->Push(frame);
    DetectionFrame joined = frame;
    for (auto& view : joined.views) JoinShadowMasks(&view, kShadowJoinGap);
    return inner_->Push(joined);
  }
  std::vector<CandidateFrame> Flush() override { return inner_->Flush(); }
  long cnn_masks_on_occluders() const override { return inner_->cnn_masks_on_occluders(); }
  void SetPointsCallback(std::function<void(const FramePoints&)> callback) override {
    inner_->SetPointsCallback(std::move(callback));
  }

 private:
  std::unique_ptr<Reconstructor> inner_;
};

}  // namespace

bool MakesWeakPoints(ReconstructMethod method, const ReconstructOptions& options) {
  return method == ReconstructMethod::kPointcloud && options.weak_max_vetoes > 0;
}

std::unique_ptr<Reconstructor> MakeReconstructor(ReconstructMethod method, const Rig& rig,
                                                 const std::vector<DetectionCamera>& cameras,
                                                 const ReconstructOptions& options) {
  options.Check();
  std::vector<Camera> chosen;
  for (const DetectionCamera& d : cameras) {
    const auto id = rig.Find(d.name);
    if (!id) {
      std::string names;
      for (const Camera& c : rig.cameras()) names += (names.empty() ? "" : ", ") + c.name();
      ThrowInput("camera '{}' of the detections is not in the calibration (which has: {})",
                 d.name, names);
    }
    const Camera& c = rig.camera(*id);
    if (c.width() != d.width || c.height() != d.height) {
      ThrowInput("camera '{}': the detections are {}x{}, the calibration says {}x{}", d.name,
                 d.width, d.height, c.width(), c.height());
    }
    chosen.push_back(c);
  }
  auto inner = method == ReconstructMethod::kPointcloud
                   ? reconstruct_internal::MakePointcloud(std::move(chosen), options)
                   : reconstruct_internal::MakeStereo(std::move(chosen), options);
  if (options.separate_shadows) return inner;
  return std::make_unique<ShadowJoiner>(std::move(inner));
}

namespace {

// First and last frame of a detections file, from its "frame N" lines only (the masks are
// parsed by the DetectionsReader pass that follows): candidates.csv declares its range first.
std::pair<long long, long long> FrameRange(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) ThrowInput("{}: cannot open the detections file", path.string());
  std::string line;
  long long first = -1, last = -1;
  while (std::getline(in, line)) {
    if (line.rfind("frame ", 0) != 0) continue;
    const long long f = std::atoll(line.c_str() + 6);
    if (first < 0) first = f;
    last = f;
  }
  return {first, last};
}

}  // namespace

ReconstructSummary ReconstructDetections(const std::filesystem::path& detections, const Rig& rig,
                                         ReconstructMethod method,
                                         const ReconstructOptions& options,
                                         const std::filesystem::path& out,
                                         const std::function<void(long, long)>& progress,
                                         std::function<void(const FramePoints&)> points) {
  DetectionsReader reader(detections);  // checks the header first
  auto reconstructor = MakeReconstructor(method, rig, reader.cameras(), options);
  if (points) reconstructor->SetPointsCallback(std::move(points));
  const auto [first, last] = FrameRange(detections);
  ReconstructSummary summary;
  if (first < 0) {
    // No frames: read the (empty) file to check its trailer, write nothing usable.
    DetectionFrame f;
    while (reader.Read(&f)) {
    }
    ThrowInput("{}: no frames to reconstruct", detections.string());
  }
  CandidatesWriter writer(out, frame_t(first), frame_t(last), MakesWeakPoints(method, options));
  const auto write = [&](const CandidateFrame& c) {
    summary.candidates += static_cast<long>(c.candidates.size());
    writer.Write(c);
  };
  DetectionFrame frame;
  while (reader.Read(&frame)) {
    if (auto c = reconstructor->Push(frame)) write(*c);
    ++summary.frames;
    if (progress) progress(summary.frames, last - first + 1);
  }
  for (const auto& c : reconstructor->Flush()) write(c);
  writer.Commit();
  summary.cnn_masks_on_occluders = reconstructor->cnn_masks_on_occluders();
  return summary;
}

}  // namespace aviary
