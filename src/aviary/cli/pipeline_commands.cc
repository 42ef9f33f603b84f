// `aviary run` (the whole pipeline over a recording) and `aviary wild benchmark` (the WILD
// protocol end to end); docs/pipeline.md and docs/wild.md.
#include <chrono>
#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "aviary/calib/calibration_io.h"
#include "aviary/cli/command.h"
#include "aviary/cli/stage_options.h"
#include "aviary/io/recording.h"
#include "aviary/pipeline/run.h"
#include "aviary/pipeline/wild_benchmark.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include <unistd.h>

namespace aviary::cli {
namespace {

namespace fs = std::filesystem;

// A scratch directory removed on scope exit (the benchmark's run outputs when not kept).
class ScratchDir {
 public:
  ScratchDir()
      : path_(fs::temp_directory_path() / fmt::format("aviary-wild-benchmark-{}", ::getpid())) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Progress every 10% or 15 s, with the rate and an estimate of the time left.
std::function<void(const RunProgress&)> ProgressLogger(const std::string& what) {
  auto next_percent = std::make_shared<long>(0);
  auto last_log = std::make_shared<double>(0);
  return [=](const RunProgress& p) {
    const long percent = p.done * 100 / std::max(1L, p.total);
    if (percent < *next_percent && p.seconds - *last_log < 15 && p.done != p.total) return;
    *next_percent = percent / 10 * 10 + 10;
    *last_log = p.seconds;
    const double rate = p.seconds > 0 ? p.done / p.seconds : 0;
    const double left = rate > 0 ? (p.total - p.done) / rate : 0;
    spdlog::info("{}: {} of {} frame-sets ({}%), {:.1f} frame-sets/s, about {:.0f} s left", what,
                 p.done, p.total, percent, rate, left);
  };
}

void PrintRunSummary(const RunSummary& s, const fs::path& out) {
  const long sets = s.frames + s.preroll;
  // With --detections nothing is decoded: no ratio to print.
  const std::string versus_decoding =
      s.decode_seconds > 0
          ? fmt::format("{:.2f}x the time of decoding them alone ({:.1f} s)",
                        s.wall_seconds / s.decode_seconds, s.decode_seconds)
          : std::string("from given detections (no video decoded)");
  fmt::print(
      "aviary run: {} frame-sets ({} of pre-roll) in {:.1f} s: {:.1f} frame-sets/s, {}\n"
      "  detect {:.1f} s ({} masks, {} from the CNN{}{}), reconstruct {:.1f} s ({} candidates{}), "
      "track {:.2f} s ({} tracks, {} points{})\n"
      "  outputs in {}: detections.rle, candidates.csv, tracks.csv, tracks_mot3d.txt, "
      "summary.json\n",
      sets, s.preroll, s.wall_seconds, s.wall_seconds > 0 ? sets / s.wall_seconds : 0.0,
      versus_decoding,
      s.detect_seconds, s.masks, s.cnn_masks, s.segmenter.empty() ? "" : ": " + s.segmenter,
      s.cnn_runs > 0 ? fmt::format("; it ran on {} view-frames{}", s.cnn_runs,
                                   s.cnn_stale > 0
                                       ? fmt::format(", {} reused masks dropped as stale",
                                                     s.cnn_stale)
                                       : "")
                     : "",
      s.reconstruct_seconds, s.candidates,
      s.cnn_masks_on_occluders > 0
          ? fmt::format("; {} CNN masks on the occluders left out", s.cnn_masks_on_occluders)
          : "",
      s.track_seconds, s.tracks, s.track_points,
      (s.joined_tracks > 0
           ? fmt::format("; {} joined to earlier ones after a rest, landing, take-off or "
                         "stop-over", s.joined_tracks)
           : "") +
          (s.weak_tracks > 0 ? fmt::format("; {} weak tracks dropped", s.weak_tracks) : ""),
      out.string());
}

class RunCommand : public Command {
 public:
  void Register(OptionRegistry& r) override {
    r.Add("recording", &recording_, "recording directory (docs/formats.md)");
    r.Add("detections", &options_.detections,
          "reconstruct and track these detections (detections.rle) instead of detecting the "
          "recording; then --recording is optional (its frame rate is used when given)");
    r.Add("fps", &fps_, "frame rate with --detections and no --recording, Hz");
    r.Add("calibration", &calibration_,
          "calibration of the recording's cameras (default: the one its manifest names)");
    r.Required(r.Add("out", &out_, "output directory to create (must not exist or be empty)"));
    r.Add("start", &options_.start, "first frame to process");
    r.Add("frames", &options_.frames, "frames to process from --start (-1: to the end)");
    r.Add("tokens", &options_.tokens,
          "frame-sets in flight at once, which bounds the memory (docs/pipeline.md); 0: 2 x the "
          "cores, at least 3");
    stages_.Register(r, &options_);
  }
  void Run(const OptionRegistry& r) override {
    if (recording_.empty() && options_.detections.empty()) {
      ThrowInput("--recording is required (or --detections with --calibration)");
    }
    std::optional<Recording> recording;
    if (!recording_.empty()) recording = Recording::Open(recording_);
    fs::path calibration = calibration_;
    if (calibration.empty()) {
      if (!recording || !recording->calibration()) {
        ThrowInput("--calibration is needed: {}",
                   recording ? "the recording " + recording_.string() + " names none in its manifest"
                             : "no --recording names one");
      }
      calibration = *recording->calibration();
    }
    if (!(fps_ > 0)) ThrowInput("--fps {}: expected a frame rate > 0", fps_);
    const Rig rig = ReadCalibration(calibration);
    if (options_.detections.empty()) stages_.Apply(&options_);
    else stages_.ApplyWithoutDetectors(&options_);
    const RunSummary summary =
        options_.detections.empty()
            ? RunPipeline(*recording, rig, options_, out_, ProgressLogger("run"))
            : RunFromDetections(rig, options_,
                                recording && recording->fps() > 0 ? recording->fps() : fps_, out_,
                                ProgressLogger("run"));
    r.WriteEffective(out_ / "options.toml");
    PrintRunSummary(summary, out_);
  }

 private:
  fs::path recording_, calibration_, out_;
  double fps_ = 40;
  RunOptions options_;
  StageOptions stages_;
};

class WildBenchmark : public Command {
 public:
  void Register(OptionRegistry& r) override {
    r.Required(r.Add("dataset", &dir_, "WILD dataset directory (with its recording)"));
    r.Add("candidates", &candidates_,
          "use these candidates (candidates.csv of `aviary run` or `aviary reconstruct`) "
          "instead of detecting and reconstructing the recording");
    r.Add("detections", &options_.detections,
          "reconstruct these detections (detections.rle of the recording) instead of detecting");
    r.Add("run_out", &run_out_,
          "keep the run's outputs (detections, candidates, tracks of the whole recording) in "
          "this new directory; default: a temporary one, removed");
    r.Add("oracle", &bench_.oracle, "score the oracle: every join kept, the best leaf counts");
    r.Add("json", &json_, "also write the results as JSON here (effective options beside it)");
    r.Add("tracks_dir", &bench_.tracks_dir,
          "write every sequence's tracks to DIR/seq_<seq_id>_tracks.csv (DIR is created)");
    r.Add("merge_distance", &bench_.merge_distance, "merge candidates closer than this, metres");
    r.Add("departure_radius", &bench_.departures.radius,
          "departures: a track starting within this of a track that then stays and fades is the "
          "bird flying off, the other its ghost on the perch (metres; 0: off; docs/track.md)");
    r.Add("departure_stay_distance", &bench_.departures.stay_distance,
          "departures: the ghost stays within this of the perch, metres");
    r.Add("departure_distance", &bench_.departures.depart_distance,
          "departures: the bird flies farther than this from the perch, metres");
    r.Add("departure_ghost_frames", &bench_.departures.ghost_frames,
          "departures: the ghost ends within this many frames of the take-off (or at the "
          "sequence's end)");
    r.Add("twin_distance", &bench_.twins.distance,
          "twins: a track that ends while another was within this of it over its last "
          "--twin-frames frames and goes on is continued by that twin's later points (one bird's "
          "cloud cut in two; metres; 0: off; docs/track.md)");
    r.Add("twin_frames", &bench_.twins.frames, "twins: the frames the two tracks are that near");
    r.Add("extend_end", &bench_.ends.extend_end,
          "a track ending within this many frames of a sequence's last frame is followed "
          "forward through the candidates to it (0: off; docs/track.md)");
    r.Add("failure_distance", &bench_.failure_distance,
          "failure analysis: a sequence fails beyond this distance, metres");
    r.Add("match_distance", &bench_.match_distance,
          "failure analysis: a hypothesis is on a bird within this distance, metres");
    stages_.Register(r, &options_);
  }
  void Run(const OptionRegistry& r) override {
    const WildDataset dataset = WildDataset::Open(dir_);
    if (!bench_.tracks_dir.empty()) fs::create_directories(bench_.tracks_dir);
    // With given detections or candidates no detector runs: its model is not loaded.
    if (options_.detections.empty() && candidates_.empty()) stages_.Apply(&options_);
    else stages_.ApplyWithoutDetectors(&options_);
    options_.tracker.fps = dataset.fps();
    bench_.tracker = options_.tracker;
    bench_.rests = options_.rests;  // per sequence (and in the run's own tracks)
    std::vector<CandidateFrame> candidates;
    std::string source;
    if (!candidates_.empty()) {
      candidates = ReadCandidates(candidates_);
      source = candidates_.string();
    } else {
      std::optional<ScratchDir> temp;
      fs::path out = run_out_;
      if (out.empty()) {
        temp.emplace();
        out = temp->path() / "run";
      }
      spdlog::info("wild benchmark: detecting and reconstructing the recording ({} method)",
                   ToString(options_.method));
      const RunSummary s =
          options_.detections.empty()
              ? RunPipeline(dataset.recording(), dataset.rig(), options_, out, ProgressLogger("run"))
              : RunFromDetections(dataset.rig(), options_, dataset.fps(), out,
                                  ProgressLogger("run"));
      PrintRunSummary(s, out);
      candidates = ReadCandidates(out / "candidates.csv");
      source = fmt::format("{} method, {}", ToString(options_.method),
                           !options_.detections.empty() ? "detections " + options_.detections.string()
                           : s.segmenter.empty()        ? "background subtraction only"
                                                        : "fused with " + s.segmenter);
    }
    std::optional<MotSequence> truth;
    const fs::path gt = dir_ / "truth" / "gt_mot3d.txt";
    if (fs::exists(gt)) truth = ReadMotFile(gt, MotFormat::kMot3d, MotRole::kGroundTruth);
    const WildBenchmarkResult result =
        RunWildBenchmark(dataset, candidates, bench_, truth ? &*truth : nullptr);
    if (!json_.empty()) {
      nlohmann::json j = WildEvalToJson(result.eval);
      j["method"] = ToString(options_.method);
      j["oracle"] = bench_.oracle;
      if (result.analysed) {
        for (const auto& [f, n] : result.failures) j["failures"][ToString(f)] = n;
      }
      for (const auto& q : result.sequences) {
        nlohmann::json row = {{"seq_id", q.seq_id},   {"length", q.length},
                              {"predicted", q.predicted}};
        if (q.predicted) {
          row["prediction"] = {q.prediction.x(), q.prediction.y(), q.prediction.z()};
          row["start_distance"] = q.start_distance;
          row["distance"] = q.distance;
        }
        if (result.analysed) row["failure"] = ToString(q.failure);
        j["sequences"].push_back(row);
      }
      WriteFileAtomically(json_, j.dump(2) + "\n");
      r.WriteEffective(EffectiveOptionsPathFor(json_, false));
    }
    fmt::print("WILD benchmark{}: {} ({} motion sequences)\n{}", bench_.oracle ? " (oracle)" : "",
               source, dataset.motion_count(), FormatWildTable(result.eval));
    if (result.analysed) fmt::print("\n{}", FormatWildFailures(result));
  }

 private:
  fs::path dir_, candidates_, run_out_, json_;
  RunOptions options_;
  StageOptions stages_;
  WildBenchmarkOptions bench_;
};

}  // namespace

std::vector<CommandSpec> PipelineCommands() {
  return {
      Spec<RunCommand>("run", "the whole pipeline over a recording: detect, reconstruct, track"),
      Spec<WildBenchmark>("wild benchmark",
                          "the WILD protocol end to end: AC@0.1/0.3/0.5/1.0 m by length"),
  };
}

}  // namespace aviary::cli
