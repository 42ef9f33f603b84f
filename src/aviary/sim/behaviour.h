// The behaviour model: who perches where, for how long, when and where each bird flies, who
// sings to whom, who displaces whom. It produces the ground truth of a simulated session:
// every bird's head and tail at every frame, the true stationary periods (from landing to
// take-off) and trips between them, the songs, and the social structure (pair bonds and a
// dominance order of the males) that the social analysis must recover.
//
// Design (docs/sim.md has the parameters and why): an event-driven simulation in continuous
// time. Each bird alternates stationary periods and trips. A stationary period's duration is
// drawn from a two-piece log-normal fitted to the paper's percentiles (3.7 / 17.6 / 165 s);
// a trip has one or more flight legs with brief pauses between them (on the wall mesh, the
// floor or a perch), which is what makes long motion sequences. Where a bird flies depends on
// distance (nearby perches are preferred), on free space, and on the social structure:
// bonded females and males seek each other, males approach other males, and a male landing
// near a lower-ranked male makes him leave within a second (a displacement).
#pragma once

#include <cstdint>
#include <vector>

#include "aviary/sim/scene.h"

namespace aviary {

struct BehaviourOptions {
  // Stationary durations (seconds) are drawn from a two-piece log-normal with this median
  // and 10th/90th percentiles. Displacements (a bird made to leave early) and the session's
  // ends shorten the periods actually observed, so these are set above the paper's measured
  // 3.7 / 17.6 / 165 s such that the measured ones land on them (docs/sim.md).
  double stationary_median_s = 19.0;
  double stationary_p10_s = 3.8;
  double stationary_p90_s = 300.0;
  double stationary_min_s = 0.5;
  double stationary_max_s = 600.0;
  // Trips: the number of flight legs is 1 + Geometric(extra_leg_probability).
  double extra_leg_probability = 0.3;
  double pause_min_s = 0.3;  // pauses between legs of one trip (inside a motion sequence)
  double pause_max_s = 2.0;
  // A leg lasts take_off_landing_s + distance / speed, speed uniform in [min, max] (m/s);
  // crossing the 6 m aviary takes about a second at the top speed (the paper).
  double take_off_landing_s = 0.7;
  double speed_min_mps = 2.0;
  double speed_max_mps = 6.0;
  double arc_height_m = 0.25;  // how far a flight path bulges upwards, at most
  // Destinations: weight exp(-distance / distance_scale_m) times a weight by kind.
  double distance_scale_m = 1.7;
  double floor_weight = 0.15;  // share of the floor among all destinations (feeding)
  double wall_weight = 0.08;   // the wall mesh (pauses mostly)
  double min_spacing_m = 0.12;  // body centres closer than this are not chosen
  // Social structure.
  double bond_attraction = 6.0;     // weight factor for a spot near one's bonded partner
  double partner_seek_probability = 0.7;   // a trip goes straight to the bonded partner
  double male_approach_probability = 0.5;  // a male's trip targets another male
  double displacement_probability = 0.9;   // lower-ranked male leaves when approached
  double female_leave_probability = 0.8;   // a female leaves a non-bonded male's approach
  double interaction_distance_m = 0.5;     // the paper's interaction distance
  double leave_window_s = 1.0;             // a displaced bird leaves within this time
  // Songs (males, while stationary): Poisson rates per second by context.
  double song_rate_near_bonded = 0.2;
  double song_rate_near_female = 0.003;
  double song_rate_alone = 0.01;
  // Small moves inside a stationary period: hops along the perch (< 10 cm, the annotators'
  // threshold) and turns, at this rate per second.
  double small_move_rate = 0.03;
  double small_move_max_m = 0.08;
  // The session is simulated from this long before frame 0, so that it starts in a steady
  // state (birds mid-way through their perching periods).
  double warm_up_s = 300.0;
};

struct SocialTruth {
  std::vector<std::pair<bird_t, bird_t>> pair_bonds;  // (female, male)
  std::vector<bird_t> dominance;                       // males, most dominant first
};

struct TruePeriod {
  bird_t bird;
  bool stationary = true;     // stationary period, or a trip between two of them
  frame_t start, end;         // inclusive, clamped to the session
  bool truncated = false;     // cut by the start or the end of the session
};

struct BehaviourTruth {
  std::vector<FramePoses> poses;    // [frame][bird]
  std::vector<TruePeriod> periods;  // per bird in time order, stationary and trips alternating
  SocialTruth social;
};

BehaviourTruth SimulateBehaviour(const AviaryScene& scene, const std::vector<BirdIdentity>& flock,
                                 const BehaviourOptions& options, long frames, double fps,
                                 std::uint64_t seed);

// Checks options; InputError naming the option otherwise.
void ValidateBehaviourOptions(const BehaviourOptions& options);

}  // namespace aviary
