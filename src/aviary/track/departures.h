// Departures: a bird leaves its perch and leaves a ghost behind. For a few dozen frames after
// a take-off the empty perch keeps a 3D candidate: the CNN's mask, reused until its next run
// (--cnn-every), and background subtraction's "revealed background" (the model had learnt the
// perched bird, so the empty perch now differs from it). The tracker then holds two tracks
// there: one that stays on the ghost and ends when the ghost fades, and one that flies off
// (started at the take-off, or followed back to the first frame by the start rule on the same
// candidates as the first). Which of them is the bird is a coin toss for the nearest-track
// rule of the WILD protocol; on the 5-minute scene about half of the failures were hypotheses
// that stayed on the perch while the bird flew (docs/track.md, "Departures").
//
// SpliceDepartures settles it with what a ghost does and a bird does not: a track B that
// starts next to a track A (within `radius` of A at B's first frame), flies more than
// `depart_distance` away from that point, while A stays within `stay_distance` of it and
// ends within `ghost_frames` frames of B's first frame (the ghost fades; a track that sits on
// longer is a bird, whether the input ends there or not). Then the bird is B: A's points
// before B's first frame are joined to B (keeping A's id), and what is left of A becomes its
// own track from the first frame where B is more than `radius` from it (dropped if shorter
// than the tracker's min_track_frames). A perched neighbour next to a bird that takes off
// does not end within ghost_frames, and keeps its track. Departures are spliced one at a
// time, the earliest take-off first, so that a bird that lands and takes off again is one
// track (the spliced bird can be the A of a later departure; a ghost is never a B); and every
// other track that starts with B and that B departs from the same way (a second ghost on the
// same perch, both followed back to a sequence's first frame) is cut to its ghost part too.
#pragma once

#include <map>
#include <optional>
#include <vector>

#include "aviary/track/track.h"

namespace aviary {

struct DepartureOptions {
  double radius = 0.2;           // metres; 0: off
  double stay_distance = 0.3;    // metres
  double depart_distance = 0.5;  // metres
  int ghost_frames = 60;         // 1.5 s at 40 Hz
  // InputError naming the flag (--departure-...) for a negative, non-finite or absurd value.
  void Check() const;
};

// Rests: a bird that stops (a pause on the wall mesh, the floor or a perch between two legs
// of a trip, "0.3 to 2 s") sits still where background subtraction stops seeing it, and the
// CNN, run every --cnn-every frames, may not find it before it flies on: its track ends, and
// another begins where it ended, after more frames than the tracker's --max-gap joins. A
// track that begins within `distance` of where another ended, 1 to `max_gap` frames later, is
// the same bird resumed. Nearest pairs first (then the shortest gap, the lowest ids); each end
// and start joins once; the frames between are filled on the straight line (filled points).
//
// Landings and take-offs: a bird that lands is often lost on its way down (it slows, drops
// past the perches and meets its own shadow on the floor: background subtraction and the
// 3D checks miss it for 10 to 20 frames) and found again sitting, up to a metre from where
// its flight track ended; a bird that takes off is found again flying, its sitting track
// ended where it left. The tracker's joins refuse both (the speed changes by more than
// --join-max-speed-change). A *landing*: a track that ends flying (speed at least
// `flight_speed`) and one that begins nearly still (at most `still_share` of that speed) 1 to
// `flight_gap` frames later, ahead of the end on its line of flight: at most
// `flight_lateral` off the line, and no farther along it than `flight_reach` times the end
// speed times the time between plus `flight_lateral`. A *take-off* is the same backwards in
// time (an end still, a later start flying away from it). These join in the same
// nearest-first order as rests (a rest by its distance over `distance`, a flight by its
// offset from the line over `flight_lateral`).
struct RestOptions {
  int max_gap = 60;       // frames (1.5 s at 40 Hz); 0: off
  double distance = 0.15;  // metres
  int flight_gap = 100;          // frames (2.5 s); 0: no landings or take-offs joined
  double flight_lateral = 0.15;  // metres
  double flight_speed = 1.0;     // m/s
  double still_share = 0.5;      // of the flying end's speed
  double flight_reach = 1.5;     // the flight covers at most this share of end speed x time
  // Stop-overs: an end and a start 1 to stopover_gap frames later, both flying (at least
  // flight_speed), the end's line of flight ahead and the start's behind meeting within
  // flight_lateral, each within its reach (flight_reach x its speed x the time between, plus
  // flight_lateral): a pause on a perch or the mesh between two legs of a trip that nothing
  // saw. 0: off.
  int stopover_gap = 40;  // frames (1 s)
  bool Active() const;  // rests, flights or stop-overs on
  int Window() const;   // the longest gap joined, frames
  // InputError naming the flag (--rest-gap, --rest-distance, --flight-..., --still-share,
  // --stopover-gap) for a value out of range.
  void Check() const;
};

// Twins: DBSCAN can cut one bird's cloud in two (head and tail, 8 to 12 cm apart), and the
// tracker then holds two tracks on it; when the two halves merge again, one of the tracks
// ends on the bird while its twin goes on with it. A track that ends before the frame range's
// last frame while another track was within `distance` of it at each of its last `frames`
// frames and goes on after it is continued by a copy of that twin's later points (the twin
// keeps them too: which of the two a WILD hypothesis is does not matter then). Earliest end
// first, the nearest twin (mean distance over those frames, then the lowest id); a continued
// track may be continued again. Perched neighbours sit 12 cm apart or more (docs/sim.md),
// hence the default distance.
struct TwinOptions {
  double distance = 0.12;  // metres; 0: off
  int frames = 5;
  // InputError naming the flag (--twin-distance, --twin-frames) for a value out of range.
  void Check() const;
};
std::vector<Track> FollowTwins(std::vector<Track> tracks, const TwinOptions& options);

// End of the input: a bird that lands slows down beside perched birds, and the conservative
// tracker often stops a few frames before the sequence's last frame (its tracklet ends on an
// ambiguity or a dropped frame, and what follows is too short or too near others to be
// joined), leaving the hypothesis on the approach, 0.1 to 0.3 m from where the bird sits. A
// track ending within `extend_end` frames of the last frame of `frames` is followed forward,
// as TrackerOptions::extend_start follows tracks back to the first: per later frame the
// candidate nearest either its last point taken or that point moved on at the track's last
// velocity, within link_distance + join_distance_per_frame x (frames since the last one
// taken), up to max_gap frames without one; frames between are filled on the straight line.
// The candidates taken are not exclusive (another track may hold one too).
struct EndOptions {
  int extend_end = 40;  // frames; 0: off
  // InputError naming the flag (--extend-end) for a value out of range.
  void Check() const;
};
std::vector<Track> ExtendEnds(std::vector<Track> tracks, const std::vector<CandidateFrame>& frames,
                              const TrackerOptions& tracker, const EndOptions& options);

// `tracks` of one frame range (after SpliceDepartures), `fps` the frame rate (for the filled
// points' velocity). Returns the tracks with rests, landings and take-offs joined (every
// possible join taken greedily in key order: score, gap, the two ids; each end and start
// once), ids renumbered as SpliceDepartures does. Deterministic; as given when
// !options.Active().
std::vector<Track> JoinRests(std::vector<Track> tracks, double fps, const RestOptions& options);

// JoinRests on a stream: the tracks of `aviary track` and `aviary run`, joined as they come
// out of the streaming Tracker, in bounded memory. Per pushed frame, give it the starts
// (Tracker::TakeStarted) and the tracks (Tracker::TakeFinished) the tracker gave out; it
// returns the tracks complete, joined (the head's id; the ids of the tracks joined to it are
// not used again). An end is decided once it is `lag` + 2 (Window() + 1) frames old: by then
// every start within the window and every end competing for those starts is known (`lag`:
// TrackerOutputLag, how late the tracker gives out a start or a finished track), so the
// joins are JoinRests' over the whole input, unrenumbered. Held: the tracks that ended within
// that many frames, and those whose end joined the start of a track still running (until it
// ends). Off (tracks passed through as given) when !options.Active().
class RestJoiner {
 public:
  RestJoiner(const RestOptions& options, double fps, long long lag);
  std::vector<Track> Push(long long now, std::vector<TrackStart> starts,
                          std::vector<Track> finished);
  // After Tracker::Finish(): every track left, joined.
  std::vector<Track> Finish(std::vector<TrackStart> starts, std::vector<Track> finished);
  // The same, taking what `tracker` gives out: after tracker.Push(frame `now`), and in place
  // of tracker.Finish().
  std::vector<Track> PushFrom(long long now, Tracker& tracker);
  std::vector<Track> FinishFrom(Tracker& tracker);
  std::size_t held() const { return nodes_.size(); }
  // Tracks given out so far as part of an earlier one (each join removes one track).
  long joined() const { return joined_; }

 private:
  struct Node {
    TrackPoint first;            // the track's first point
    bool started = false;        // first is known
    std::optional<Track> track;  // once finished
    bool end_decided = false;
    long next = -1;      // the track its end joined
    bool taken = false;  // its start was joined by an earlier track's end
  };
  void Add(std::vector<TrackStart> starts, std::vector<Track> finished);
  std::vector<Track> Step(long long now, bool finishing);
  RestOptions options_;
  double fps_;
  long long settle_ = 0;
  long long next_due_ = 0;      // Step has nothing new to decide before this frame
  long joined_ = 0;
  std::map<long, Node> nodes_;  // by track id
};

// The WILD benchmark's rules on the tracks of one sequence's `frames` (TrackCandidates, weak
// tracks dropped), in order: departures spliced, rests (landings, take-offs, stop-overs)
// joined, twins followed, ends extended. `aviary wild benchmark` and bench/track_scene.
std::vector<Track> ApplySequenceRules(std::vector<Track> tracks,
                                      const std::vector<CandidateFrame>& frames,
                                      const TrackerOptions& tracker,
                                      const DepartureOptions& departures,
                                      const RestOptions& rests, const TwinOptions& twins,
                                      const EndOptions& ends);

// `tracks`: the tracks of one frame range (TrackCandidates), `min_track_frames` the
// tracker's. Returns the tracks after splicing, with ids renumbered 0, 1, ... in the
// tracker's order (first frame, then first position x, y, z). Deterministic. Off (returned
// as given) when options.radius is 0.
std::vector<Track> SpliceDepartures(std::vector<Track> tracks, int min_track_frames,
                                    const DepartureOptions& options);

}  // namespace aviary
