// `aviary social analyze`: the social network analysis (src/aviary/social, docs/social.md).
#include <cmath>

#include <spdlog/spdlog.h>

#include "aviary/cli/command.h"
#include "aviary/social/from_sequences.h"
#include "aviary/social/social.h"
#include "aviary/social/tracks_input.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/wild/dataset.h"

namespace aviary::cli {
namespace {

namespace fs = std::filesystem;

// "900", "900s", "15min", "2h", "1d" -> seconds; 0 for "" (no windows).
double ParseWindow(const std::string& text) {
  if (text.empty()) return 0;
  std::size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    ThrowInput("social analyze: --window '{}' is not a duration (e.g. 900, 15min, 2h, 1d)", text);
  }
  const std::string unit = text.substr(used);
  double scale = 0;
  if (unit.empty() || unit == "s") scale = 1;
  if (unit == "min" || unit == "m") scale = 60;
  if (unit == "h") scale = 3600;
  if (unit == "d") scale = 86400;
  if (scale == 0 || !(value > 0) || !std::isfinite(value)) {
    ThrowInput("social analyze: --window '{}' is not a positive duration (units: s, min, h, d)",
               text);
  }
  return value * scale;
}

class SocialAnalyze : public Command {
 public:
  void Register(OptionRegistry& r) override {
    r.Required(r.Add("dataset", &dataset_, "WILD dataset directory (birds, songs, annotations)"));
    r.Required(r.Add("out", &out_, "output directory (must not exist, or be empty)"));
    r.Add("tracks", &tracks_,
          "identity-labelled tracks (CSV with frame,x,y,z,bird_id): their stationary periods "
          "replace the dataset's annotated ones");
    r.Add("window", &window_, "also analyse time windows of this length (900, 15min, 2h, 1d)");
    r.Add("interaction_distance_m", &o_.interaction_distance_m,
          "birds within this distance interact (m, inclusive)");
    r.Add("stay_window_s", &o_.stay_window_s,
          "an approached bird 'stayed' when it did not leave within this (s)");
    r.Add("bond_threshold", &o_.bond_threshold,
          "a female is bonded to a male who gave her more than this share of her songs");
    r.Add("min_bond_songs", &o_.min_bond_songs, "...and at least this many songs");
    r.Add("transition_max_gap_s", &o_.transition_max_gap_s,
          "consecutive interactions of a pair further apart are no transition (s)");
    r.Add("association_step_s", &o_.association_step_s, "sampling step of the association index (s)");
    r.Add("elo_k", &o_.elo_k, "Elo update factor");
  }

  void Run(const OptionRegistry& r) override {
    if (!(o_.interaction_distance_m > 0) || !(o_.stay_window_s > 0) ||
        !(o_.bond_threshold >= 0 && o_.bond_threshold < 1) || o_.min_bond_songs < 1 ||
        !(o_.transition_max_gap_s > 0) || !(o_.association_step_s > 0) || !(o_.elo_k > 0)) {
      ThrowInput("social analyze: distances, windows and steps must be > 0, bond_threshold in "
                 "[0, 1), min_bond_songs >= 1");
    }
    const double window = ParseWindow(window_);
    const WildDataset dataset = WildDataset::Open(dataset_);
    SocialInput in;
    in.fps = dataset.fps();
    in.last_frame = dataset.frames() - 1;
    for (const auto& b : dataset.birds()) in.birds.push_back({b.id, b.name, b.sex});
    if (tracks_.empty()) {
      const std::string source = (dataset_ / "sequences.csv").string();
      in.periods = PeriodsFromSequences(
          dataset.sequences(),
          [](const WildSequence& s) { return s.kind == SequenceKind::kStationary; },
          [&](const WildSequence& s) { return fmt::format("{}:{}", source, s.source_line); });
    } else {
      in.periods = StationaryPeriodsFromTracks(tracks_, in.fps, TrackStationaryOptions{});
    }
    for (const auto& s : dataset.songs()) {
      in.songs.push_back({s.bird, s.frame,
                          fmt::format("{}:{}", (dataset_ / "songs.csv").string(), s.source_line)});
    }
    const InteractionSet set = DetectInteractions(in, o_);  // validates `in`
    AtomicDirectory dir(out_);
    WriteSocialAnalysis(in, set, o_, dir.path());
    const double span = dataset.frames() / in.fps;
    int windows = 0;
    if (window > 0) {
      fs::create_directory(dir.path() / "windows");
      std::string index = "window,start_s,end_s,directory\n";
      for (double t0 = 0; t0 < span; t0 += window, ++windows) {
        const std::string name = fmt::format("w{:04d}", windows);
        fs::create_directory(dir.path() / "windows" / name);
        WriteSocialAnalysis(in, set, o_, dir.path() / "windows" / name, t0, t0 + window);
        index += fmt::format("{},{},{},windows/{}\n", windows, t0, std::min(span, t0 + window), name);
      }
      WriteFileAtomically(dir.path() / "windows.csv", index);
    }
    r.WriteEffective(dir.path() / "options.toml");
    dir.Commit();
    const auto bonds = FindPairBonds(in, set, o_);
    long counts[4] = {0, 0, 0, 0};
    for (const auto& e : set.events) ++counts[static_cast<int>(e.type)];
    fmt::print("wrote {}: {} birds, {} stationary periods, {} songs; {} approaches, {} leaves, "
               "{} stays, {} sing-to; {} displacements; {} pair bonds{}\n",
               out_.string(), in.birds.size(), in.periods.size(), in.songs.size(), counts[0],
               counts[1], counts[2], counts[3], set.displacements.size(), bonds.size(),
               windows ? fmt::format("; {} windows", windows) : "");
    if (set.songs_unplaced > 0) {
      spdlog::warn("{} songs were sung while the singer was not in a stationary period; they "
                   "reach nobody",
                   set.songs_unplaced);
    }
  }

 private:
  fs::path dataset_, out_, tracks_;
  std::string window_;
  SocialOptions o_;
};

}  // namespace

std::vector<CommandSpec> SocialCommands() {
  return {Spec<SocialAnalyze>("social analyze",
                              "interactions, pair bonds, ethograms, dominance and networks")};
}

}  // namespace aviary::cli
