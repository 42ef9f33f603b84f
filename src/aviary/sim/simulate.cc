#include "aviary/sim/simulate.h"

#include <cmath>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "aviary/calib/calibration_io.h"
#include "aviary/sim/annotate.h"
#include "aviary/sim/random.h"
#include "aviary/sim/recording_writer.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/version.h"
#include "aviary/wild/mot_io.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;

void Validate(const SimulateOptions& o) {
  if (o.out.empty()) ThrowInput("simulate: --out is required");
  if (!(o.duration_s > 0) || o.duration_s > 24 * 3600.0) {
    ThrowInput("simulate: --duration {} is outside (0, 86400] seconds", o.duration_s);
  }
  if (!(o.fps > 0) || o.fps > 1000) ThrowInput("simulate: --fps {} is outside (0, 1000]", o.fps);
  if (o.width < 32 || o.height < 32 || o.width > 8192 || o.height > 8192) {
    ThrowInput("simulate: render size {}x{} is outside 32..8192 pixels", o.width, o.height);
  }
  if (!(o.horizontal_fov_deg > 5 && o.horizontal_fov_deg < 150)) {
    ThrowInput("simulate: --hfov {} is outside (5, 150) degrees", o.horizontal_fov_deg);
  }
  if (o.birds < 1 || o.birds > 30) {
    ThrowInput("simulate: --birds {} is outside 1..30 (the distinct leg-band pairs of 6 colours)",
               o.birds);
  }
  if (o.males < -1 || o.males > o.birds) {
    ThrowInput("simulate: --males {} is outside 0..{} (or -1 for 40%)", o.males, o.birds);
  }
  if (o.codec != "ffv1" && o.codec != "h264") {
    ThrowInput("simulate: --codec '{}' is neither 'ffv1' nor 'h264'", o.codec);
  }
  if (o.seed < 0) ThrowInput("simulate: --seed must be >= 0");
  if (o.threads < 0) ThrowInput("simulate: --threads must be >= 0");
  const auto& n = o.calibration_noise;
  for (double v : {n.rotation_deg, n.translation_m, n.focal_fraction}) {
    if (!(v >= 0) || !std::isfinite(v)) ThrowInput("simulate: calibration_noise values must be >= 0");
  }
  ValidateBehaviourOptions(o.behaviour);
  o.render.Check();
}

Rig NoisyRig(const Rig& rig, const CalibrationNoiseOptions& n, std::uint64_t seed) {
  SimRandom rng(seed ^ 0x9e3779b97f4a7c15ULL);
  std::vector<Camera> cameras;
  for (const Camera& c : rig.cameras()) {
    Intrinsics in = c.intrinsics();
    const double scale = 1 + n.focal_fraction * rng.Normal();
    in.fx *= scale;
    in.fy *= scale;
    Eigen::Vector3d axis(rng.Normal(), rng.Normal(), rng.Normal());
    axis.normalize();
    const double angle = n.rotation_deg * rng.Normal() * M_PI / 180.0;
    const Eigen::Matrix3d delta = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    const Eigen::Vector3d centre =
        c.CentreInWorld() +
        n.translation_m * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    Rigid3 pose;
    pose.rotation = delta * c.cam_from_world().rotation;
    pose.translation = -pose.rotation * centre;
    cameras.emplace_back(c.name(), in, pose);
  }
  return Rig(std::move(cameras));
}

void WriteTrajectories(const fs::path& path, const std::vector<FramePoses>& poses) {
  AtomicFile file(path);
  auto& out = file.stream();
  out << "frame,bird_id,head_x,head_y,head_z,tail_x,tail_y,tail_z,state\n";
  std::string line;
  for (std::size_t f = 0; f < poses.size(); ++f) {
    for (std::size_t b = 0; b < poses[f].size(); ++b) {
      const BirdPose& p = poses[f][b];
      if (!p.present) continue;
      line.clear();
      // 0.1 mm: far below any error a tracker makes, and it keeps a 15-minute file small.
      fmt::format_to(std::back_inserter(line), "{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{}\n",
                     f, b, p.head.x(), p.head.y(), p.head.z(), p.tail.x(), p.tail.y(), p.tail.z(),
                     ToString(p.state));
      out << line;
    }
  }
  file.Commit();
}

void WriteSocial(const fs::path& path, const SocialTruth& social) {
  nlohmann::json j;
  j["format_version"] = 1;
  j["pair_bonds"] = nlohmann::json::array();
  for (auto [female, male] : social.pair_bonds) {
    j["pair_bonds"].push_back({female.value(), male.value()});
  }
  j["dominance"] = nlohmann::json::array();
  for (auto m : social.dominance) j["dominance"].push_back(m.value());
  WriteFileAtomically(path, j.dump(2) + "\n");
}

// A TOML float (fmt writes 40.0 as "40", which TOML reads as an integer).
std::string TomlFloat(double v) {
  std::string text = fmt::format("{}", v);
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
  return text;
}

}  // namespace

Rig SimulatedRig(const SimulateOptions& o) {
  BoxRigOptions rig;
  rig.box_size = o.geometry.size;
  rig.width = o.width;
  rig.height = o.height;
  rig.horizontal_fov_deg = o.horizontal_fov_deg;
  return MakeBoxRig(rig);
}

SimulateSummary RunSimulation(const SimulateOptions& o, const std::string& effective_options_toml) {
  Validate(o);
  const AviaryScene scene = MakeReferenceAviary(o.geometry);
  const Rig rig = SimulatedRig(o);
  const long frames = static_cast<long>(std::llround(o.duration_s * o.fps));
  if (frames < 1) ThrowInput("simulate: --duration {} s gives no frame at {} Hz", o.duration_s, o.fps);

  AtomicDirectory dir(o.out);  // fails now, before any work, if `out` cannot be written
  std::vector<BirdIdentity> flock;
  std::vector<FramePoses> poses;
  std::vector<TruePeriod> periods;
  SocialTruth social;
  std::vector<long> source_ids;
  if (!o.trajectories.empty()) {
    ExternalTrajectoryOptions external = o.external;
    external.max_duration_s = o.duration_s;
    ExternalTrajectories ext = LoadExternalTrajectories(o.trajectories, o.fps, scene.size, external);
    const int n = static_cast<int>(ext.source_ids.size());
    // Band colours cycle when there are more birds than distinct pairs; names are the file's ids.
    const auto bands = MakeFlock(std::min(n, 30), 0, static_cast<std::uint64_t>(o.seed));
    for (int i = 0; i < n; ++i) {
      BirdIdentity b = bands[i % bands.size()];
      b.id = bird_t(i);
      b.body_length = 0.3;
      flock.push_back(b);
    }
    poses = std::move(ext.poses);
    periods = std::move(ext.periods);
    source_ids = ext.source_ids;
    spdlog::info("simulate: {} external trajectories from {} ({} frames, scale {:.4g})", n,
                 o.trajectories.string(), poses.size(), ext.scale);
  } else {
    const int males = o.males >= 0 ? o.males : static_cast<int>(std::lround(o.birds * 0.4));
    flock = MakeFlock(o.birds, males, static_cast<std::uint64_t>(o.seed));
    spdlog::info("simulate: {} birds, {} frames ({} s at {} Hz), seed {}", flock.size(), frames,
                 o.duration_s, o.fps, o.seed);
    BehaviourTruth truth = SimulateBehaviour(scene, flock, o.behaviour, frames, o.fps,
                                             static_cast<std::uint64_t>(o.seed));
    poses = std::move(truth.poses);
    periods = std::move(truth.periods);
    social = truth.social;
  }
  const fs::path root = dir.path();
  WriteCalibration(rig, root / "calibration.toml", CalibrationFormat::kAnipose);
  // The poles, perches and trays, for `aviary reconstruct --occluders` (docs/formats.md).
  WriteOccluders(root / "occluders.toml", SceneOccluders(scene));
  const auto& n = o.calibration_noise;
  const bool noisy = n.rotation_deg > 0 || n.translation_m > 0 || n.focal_fraction > 0;
  if (noisy) {
    WriteCalibration(NoisyRig(rig, n, static_cast<std::uint64_t>(o.seed)),
                     root / "calibration_noisy.toml", CalibrationFormat::kAnipose);
  }
  const auto sequences = DeriveWildSequences(poses, periods);
  const auto songs = DeriveSongs(poses);
  WriteSequences(root / "sequences.csv", sequences);
  WriteSongs(root / "songs.csv", songs);
  std::vector<WildBird> birds;
  for (std::size_t i = 0; i < flock.size(); ++i) {
    const auto& b = flock[i];
    // External birds are named after the file's ids (their band colours may repeat).
    const std::string name =
        o.trajectories.empty() ? b.name() : fmt::format("id{}", source_ids[i]);
    birds.push_back({b.id, name, b.sex});
  }
  WriteBirds(root / "birds.csv", birds);
  fs::create_directory(root / "truth");
  WriteTrajectories(root / "truth" / "trajectories.csv", poses);
  {
    // The same truth as MOTChallenge-3D ground truth (body centres, id = bird id), for
    // `aviary eval mot --gt truth/gt_mot3d.txt --format mot3d`.
    std::vector<MotDetection> gt;
    for (std::size_t f = 0; f < poses.size(); ++f) {
      for (std::size_t b = 0; b < poses[f].size(); ++b) {
        if (!poses[f][b].present) continue;
        MotDetection d;
        d.frame = frame_t(static_cast<long>(f));
        d.id = track_t(static_cast<long>(b));
        d.position_in_world = (poses[f][b].head + poses[f][b].tail) / 2;
        d.conf = 1;
        gt.push_back(d);
      }
    }
    WriteMot3d(root / "truth" / "gt_mot3d.txt", std::move(gt));
  }
  WriteSocial(root / "truth" / "social.json", social);

  SimulateSummary summary;
  summary.frames = static_cast<long>(poses.size());
  summary.birds = static_cast<int>(flock.size());
  for (const auto& s : sequences) {
    (s.kind == SequenceKind::kStationary ? summary.stationary_sequences : summary.motion_sequences)++;
  }
  summary.songs = static_cast<long>(songs.size());
  if (!o.no_render) {
    RecordingWriteOptions write;
    write.codec = o.codec == "h264" ? VideoCodec::kH264 : VideoCodec::kFfv1;
    write.fps = o.fps;
    write.threads = o.threads;
    write.calibration = "../calibration.toml";
    spdlog::info("simulate: rendering {} cameras x {} frames at {}x{} ({})", rig.size(),
                 poses.size(), o.width, o.height, o.codec);
    RenderRecording(rig, scene, flock, poses, o.render, write, static_cast<std::uint64_t>(o.seed),
                    root);
    summary.rendered = true;
  }
  std::string dataset = fmt::format(
      "# A WILD dataset written by 'aviary simulate' (docs/formats.md).\n"
      "format_version = 1\nfps = {}\nframes = {}\nsegment = 0\ncalibration = \"calibration.toml\"\n"
      "simulated = true\nseed = {}\naviary_version = \"{}\"\n",
      TomlFloat(o.fps), summary.frames, o.seed, kVersion);
  if (summary.rendered) dataset += "recording = \"recording\"\n";
  if (noisy) dataset += "noisy_calibration = \"calibration_noisy.toml\"\n";
  WriteFileAtomically(root / "dataset.toml", dataset);
  WriteFileAtomically(root / "options.toml", effective_options_toml);
  dir.Commit();
  return summary;
}

}  // namespace aviary
