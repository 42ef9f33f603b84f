// `aviary track`: 3D tracks from candidates.csv (docs/track.md), streamed frame by frame
// through the Tracker and the RestJoiner, written as tracks.csv and optionally
// MOTChallenge-3D text.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>

#include "aviary/cli/command.h"
#include "aviary/cli/stage_options.h"
#include "aviary/reconstruct/candidates.h"
#include "aviary/track/departures.h"
#include "aviary/track/track.h"
#include "aviary/track/tracks_io.h"
#include "aviary/util/error.h"
#include "aviary/wild/mot_io.h"

namespace aviary::cli {
namespace {

namespace fs = std::filesystem;

class TrackCommand : public Command {
 public:
  void Register(OptionRegistry& r) override {
    TrackerOptions& o = options_;
    r.Required(
        r.Add("candidates", &candidates_, "candidates file (candidates.csv, docs/formats.md)"));
    r.Required(r.Add("out", &out_, "tracks file to write (tracks.csv, docs/formats.md)"));
    r.Add("mot", &mot_, "also write the tracks as MOTChallenge-3D text (for aviary eval mot)");
    r.Add("fps", &o.fps, "frame rate of the candidates, Hz (velocities are in m/s)");
    RegisterTrackerOptions(r, &o);
    RegisterRestOptions(r, &rests_);
  }

  void Run(const OptionRegistry& r) override {
    options_.Check();
    rests_.Check();
    if (SameFile(out_, candidates_))
      ThrowInput("--out {} would overwrite the candidates", out_.string());
    if (!mot_.empty() && (SameFile(mot_, candidates_) || SameFile(mot_, out_))) {
      ThrowInput("--mot {} would overwrite an input or --out", mot_.string());
    }
    if (fs::is_directory(out_)) ThrowInput("--out {} is a directory", out_.string());
    const auto started = std::chrono::steady_clock::now();
    CandidatesReader reader(candidates_);
    Tracker tracker(options_);
    RestJoiner joiner(rests_, options_.fps, TrackerOutputLag(options_));
    TracksWriter writer(out_, options_.fps);
    std::vector<MotDetection> mot;
    long points = 0, filled = 0, weak = 0;
    const auto keep = [&](std::vector<Track> tracks) {
      for (const Track& t : tracks) {
        if (IsWeakTrack(t, options_.max_weak_share)) {
          ++weak;
          continue;
        }
        writer.Write(t);
        points += static_cast<long>(t.points.size());
        for (const TrackPoint& p : t.points) {
          filled += p.filled;
          if (!mot_.empty()) {
            MotDetection d;
            d.frame = p.frame;
            d.id = t.id;
            d.position_in_world = p.position;
            d.conf = 1;
            mot.push_back(d);
          }
        }
      }
    };
    CandidateFrame frame;
    long done = 0, next_report = 1;
    const long total = reader.frames();
    while (reader.Read(&frame)) {
      tracker.Push(frame);
      keep(joiner.PushFrom(frame.frame.value(), tracker));
      if (++done * 10 >= next_report * total) {
        spdlog::info("track: {} of {} frames ({}%)", done, total, done * 100 / total);
        next_report = done * 10 / total + 1;
      }
    }
    keep(joiner.FinishFrom(tracker));
    writer.Commit();
    if (!mot_.empty()) {
      WriteMot3d(mot_, std::move(mot));
      r.WriteEffective(EffectiveOptionsPathFor(mot_, false));
    }
    r.WriteEffective(EffectiveOptionsPathFor(out_, false));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    fmt::print(
        "wrote {}: {} tracks over {} frames, mean length {:.1f} frames ({} points, {} "
        "filled), in {:.2f} s ({:.3f} ms a frame){}{}\n",
        out_.string(), writer.tracks(), total,
        writer.tracks() ? static_cast<double>(points) / writer.tracks() : 0.0, points, filled,
        seconds, 1000 * seconds / total, mot_.empty() ? "" : "; MOT3D in " + mot_.string(),
        (joiner.joined() > 0
             ? fmt::format("; {} joined to earlier ones after a rest, landing, take-off or "
                           "stop-over",
                           joiner.joined())
             : "") +
            (weak > 0 ? fmt::format("; {} weak tracks dropped (--max-weak-share)", weak) : ""));
  }

 private:
  fs::path candidates_, out_, mot_;
  TrackerOptions options_;
  RestOptions rests_;
};

}  // namespace

std::vector<CommandSpec> TrackCommands() {
  return {Spec<TrackCommand>("track", "3D tracks from candidates: LPT tracklets, re-tracking")};
}

}  // namespace aviary::cli
