#include "aviary/wild/dataset.h"

#include <spdlog/spdlog.h>
#include <toml++/toml.h>

#include <cmath>
#include <set>

#include "aviary/calib/calibration_io.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/toml_file.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;

constexpr const char* kManifestName = "dataset.toml";

long RequireInt(const toml::table& root, const char* key, const fs::path& path) {
  const auto* node = root.get(key);
  if (!node) ThrowInput("{}: missing key '{}' (an integer)", path.string(), key);
  const auto value = node->value_exact<int64_t>();
  if (!value) ThrowInput("{}: key '{}' must be an integer", path.string(), key);
  return static_cast<long>(*value);
}

std::string OptionalString(const toml::table& root, const char* key, const fs::path& path,
                           const std::string& fallback) {
  const auto* node = root.get(key);
  if (!node) return fallback;
  const auto value = node->value_exact<std::string>();
  if (!value || value->empty())
    ThrowInput("{}: key '{}' must be a non-empty string", path.string(), key);
  return *value;
}

}  // namespace

WildManifest ReadWildManifest(const fs::path& path) {
  if (!fs::exists(path)) {
    ThrowInput("{}: no {} (is this a WILD dataset directory?)", path.string(), kManifestName);
  }
  const toml::table root = ReadTomlFile(path);
  WildManifest m;
  const long version = RequireInt(root, "format_version", path);
  if (version != 1) {
    ThrowInput("{}: format_version {} is not supported (this Aviary reads 1)", path.string(),
               version);
  }
  const auto* fps = root.get("fps");
  if (!fps) ThrowInput("{}: missing key 'fps' (frames per second)", path.string());
  if (!fps->is_number() || !std::isfinite(*fps->value<double>()) || *fps->value<double>() <= 0) {
    ThrowInput("{}: 'fps' must be a positive number", path.string());
  }
  m.fps = *fps->value<double>();
  m.frames = RequireInt(root, "frames", path);
  if (m.frames <= 0) ThrowInput("{}: 'frames' must be positive (got {})", path.string(), m.frames);
  if (root.contains("segment")) {
    const long segment = RequireInt(root, "segment", path);
    if (segment < 0 || segment > 1'000'000) {
      ThrowInput("{}: 'segment' must be in 0..1000000 (got {})", path.string(), segment);
    }
    m.segment = static_cast<int>(segment);
  }
  m.calibration = OptionalString(root, "calibration", path, m.calibration.string());
  m.recording_named = root.contains("recording");
  m.recording = OptionalString(root, "recording", path, m.recording.string());
  // Unknown keys are warned about, not refused: the simulator may record more about how it
  // made the dataset than this reader needs; a misspelt key still shows.
  // Keys the simulator writes about how it made the dataset are known too (docs/formats.md).
  static const std::set<std::string> kKnown = {
      "format_version", "fps",       "frames", "segment",        "calibration",
      "recording",      "simulated", "seed",   "aviary_version", "noisy_calibration"};
  for (const auto& [key, node] : root) {
    if (!kKnown.count(std::string(key.str()))) {
      spdlog::warn("{}: unknown key '{}' ignored", path.string(), key.str());
    }
  }
  return m;
}

void WriteWildManifest(const fs::path& path, const WildManifest& m) {
  std::string fps = fmt::format("{}", m.fps);
  if (fps.find_first_of(".e") == std::string::npos) fps += ".0";  // a TOML float
  std::string text = fmt::format(
      "format_version = {}\nfps = {}\nframes = {}\nsegment = {}\ncalibration = \"{}\"\n",
      m.format_version, fps, m.frames, m.segment, m.calibration.generic_string());
  // The default recording directory is left implicit so that it may be absent.
  if (m.recording_named) text += fmt::format("recording = \"{}\"\n", m.recording.generic_string());
  WriteFileAtomically(path, text);
}

WildFrames::WildFrames(MultiViewReader reader, frame_t first, frame_t start, frame_t last,
                       long requested_preroll)
    : reader_(std::move(reader)),
      first_(first),
      start_(start),
      last_(last),
      requested_preroll_(requested_preroll) {
  reader_.Seek(first_);
}

bool WildFrames::Next(WildFrame& frame) {
  if (reader_.next_frame() > last_) return false;
  if (!reader_.Read(frame.views, &frame.frame)) return false;
  frame.preroll = frame.frame < start_;
  return true;
}

WildDataset WildDataset::Open(const fs::path& dir) {
  if (!fs::is_directory(dir)) {
    ThrowInput("{}: WILD dataset directory does not exist (or is not a directory)", dir.string());
  }
  WildDataset d;
  d.dir_ = dir;
  d.manifest_ = ReadWildManifest(dir / kManifestName);
  d.rig_ = ReadCalibration(dir / d.manifest_.calibration);
  if (d.rig_.empty()) ThrowInput("{}: no cameras", (dir / d.manifest_.calibration).string());
  d.birds_ = ReadBirds(dir / "birds.csv");
  d.sequences_ = ReadSequences(dir / "sequences.csv");
  d.songs_ = ReadSongs(dir / "songs.csv");

  const std::string sequences_file = (dir / "sequences.csv").string();
  const long frames = d.manifest_.frames;
  for (std::size_t i = 0; i < d.sequences_.size(); ++i) {
    const WildSequence& s = d.sequences_[i];
    if (!d.FindBird(s.bird)) {
      ThrowInput("{}:{}: bird_id {} is not in birds.csv", sequences_file, s.source_line,
                 s.bird.value());
    }
    if (s.segment != d.manifest_.segment) {
      ThrowInput("{}:{}: segment {}, but the dataset is segment {} (dataset.toml)", sequences_file,
                 s.source_line, s.segment, d.manifest_.segment);
    }
    if (s.end_frame.value() >= frames) {
      ThrowInput("{}:{}: end_frame {} is not before the recording's {} frames (dataset.toml)",
                 sequences_file, s.source_line, s.end_frame.value(), frames);
    }
    if (s.kind == SequenceKind::kMotion) d.motion_.push_back(i);
  }
  const std::string songs_file = (dir / "songs.csv").string();
  for (const WildSong& song : d.songs_) {
    if (!d.FindBird(song.bird)) {
      ThrowInput("{}:{}: bird_id {} is not in birds.csv", songs_file, song.source_line,
                 song.bird.value());
    }
    if (song.frame.value() >= frames) {
      ThrowInput("{}:{}: frame {} is not before the recording's {} frames (dataset.toml)",
                 songs_file, song.source_line, song.frame.value(), frames);
    }
  }

  const fs::path recording_dir = dir / d.manifest_.recording;
  if (fs::exists(recording_dir) || d.manifest_.recording_named) {
    d.recording_ = Recording::Open(recording_dir);
    const long common = d.recording_->common_frame_count();
    if (common < frames) {
      ThrowInput("{}: the recording has {} frames in common, fewer than the {} of dataset.toml",
                 recording_dir.string(), common, frames);
    }
    d.warnings_ = CheckRecordingAgainstRig(*d.recording_, d.rig_);
    const double recorded_fps = d.recording_->fps();
    if (recorded_fps > 0 && std::abs(recorded_fps - d.fps()) > 0.01 * d.fps()) {
      d.warnings_.push_back(fmt::format("{}: the videos say {} Hz, dataset.toml {} Hz; using {}",
                                        recording_dir.string(), recorded_fps, d.fps(), d.fps()));
    }
    for (const auto& warning : d.warnings_) spdlog::warn("{}", warning);
  }
  return d;
}

const WildSequence* WildDataset::FindSequence(long seq_id) const {
  for (const auto& s : sequences_) {
    if (s.seq_id == seq_id) return &s;
  }
  return nullptr;
}

const WildBird* WildDataset::FindBird(bird_t id) const {
  for (const auto& b : birds_) {
    if (b.id == id) return &b;
  }
  return nullptr;
}

const WildSequence& WildDataset::motion(std::size_t index) const {
  if (index >= motion_.size()) {
    ThrowInput("{}: motion sequence index {} is out of range (the dataset has {}: 0..{})",
               dir_.string(), index, motion_.size(), static_cast<long>(motion_.size()) - 1);
  }
  return sequences_[motion_[index]];
}

const Recording& WildDataset::recording() const {
  if (!recording_) {
    ThrowInput("{}: the dataset has no recording ({} is absent; it was made without rendering)",
               dir_.string(), (dir_ / manifest_.recording).string());
  }
  return *recording_;
}

WildFrames WildDataset::Frames(std::size_t index, long preroll) const {
  return SequenceFrames(motion(index), preroll);
}

WildFrames WildDataset::SequenceFrames(const WildSequence& sequence, long preroll) const {
  if (preroll < 0) ThrowInput("pre-roll must be >= 0 frames (got {})", preroll);
  const Recording& rec = recording();
  std::vector<std::string> names;
  for (const Camera& camera : rig_.cameras()) names.push_back(camera.name());
  const frame_t first(std::max<long>(0, sequence.start_frame.value() - preroll));
  return WildFrames(MultiViewReader(rec, names), first, sequence.start_frame, sequence.end_frame,
                    preroll);
}

}  // namespace aviary
