// Social network analysis (DESIGN §4 "social"; the paper's "Social network analysis"):
// interactions (approach, leave, stay, sing-to) from stationary periods and songs, pair
// bonds from songs, transition ethograms of male-female pairs, dominance from displacements
// (David's score, Elo), an association network (simple ratio index of co-perching) and
// GraphML export. Input is one type, SocialInput, made from WILD annotations or from
// identity-labelled tracks (docs/social.md has every rule, with its edge cases).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "aviary/util/ids.h"

namespace aviary {

struct SocialBird {
  bird_t id;
  std::string name;
  Sex sex = Sex::kFemale;
};

// A bird sitting still from `start` to `end` (frames, inclusive); its body centre moves
// linearly from `start_position` to `end_position` in between.
struct StationaryPeriod {
  bird_t bird;
  frame_t start, end;
  Eigen::Vector3d start_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d end_position = Eigen::Vector3d::Zero();
  std::string source;  // "sequences.csv:12", for messages
};

struct Song {
  bird_t bird;
  frame_t frame;
  std::string source;
};

struct SocialInput {
  double fps = 40;
  // The observed span: a period starting at first_frame or ending at last_frame is cut by
  // the recording, not by a landing or a take-off, so it gives no approach (at the start)
  // and no leave, stay or displacement judged past the end. last_frame < 0: not known.
  long first_frame = 0;
  long last_frame = -1;
  std::vector<SocialBird> birds;
  std::vector<StationaryPeriod> periods;
  std::vector<Song> songs;
};

// Throws InputError naming the row: an unknown bird id, a period that ends before it starts,
// two overlapping periods of one bird, non-finite positions, duplicate bird ids or names.
void ValidateSocialInput(const SocialInput& input);

struct SocialOptions {
  double interaction_distance_m = 0.5;  // the paper's interaction distance (inclusive)
  double stay_window_s = 1.0;           // "stayed" = not left within this (strictly longer)
  double bond_threshold = 0.5;          // a bond needs a share of songs strictly above this
  long min_bond_songs = 3;              // ...and at least this many songs from the male (one
                                        // stray song is not a bond; the paper has no minimum)
  double transition_max_gap_s = 60.0;   // consecutive interactions of a pair further apart
                                        // than this are not a transition
  double association_step_s = 1.0;      // sampling step of the association index
  double elo_k = 100.0;
  double elo_start = 1000.0;
};

enum class InteractionType { kApproach, kLeave, kStay, kSong };
const char* ToString(InteractionType type);  // "approach", "leave", "stay", "song"

struct Interaction {
  double time = 0;  // seconds (frame / fps)
  frame_t frame;
  bird_t actor, target;
  InteractionType type = InteractionType::kApproach;
};

struct Displacement {  // actor approached target, target left within the stay window
  double time = 0;
  bird_t winner, loser;
};

struct InteractionSet {
  std::vector<Interaction> events;  // in time order (ties: frame, actor, target, type)
  std::vector<Displacement> displacements;
  long songs_unplaced = 0;  // songs whose singer was not in a stationary period
};

InteractionSet DetectInteractions(const SocialInput& input, const SocialOptions& options);

// Dense matrices over the birds in `order` (males first, then by id): count[actor][target].
struct BirdOrder {
  std::vector<int> index_of;     // bird id -> row (-1 if unknown)
  std::vector<SocialBird> birds;  // rows in order
};
BirdOrder MalesFirst(const std::vector<SocialBird>& birds);
Eigen::MatrixXd CountMatrix(const InteractionSet& set, const BirdOrder& order,
                            InteractionType type, double t0 = -1e300, double t1 = 1e300);

struct PairBond {
  bird_t female, male;
  double share = 0;  // of the female's received songs that came from `male`
  long songs = 0;    // songs she received from him
  long total = 0;    // songs she received from any male
};
std::vector<PairBond> FindPairBonds(const SocialInput& input, const InteractionSet& set,
                                    const SocialOptions& options, double t0 = -1e300,
                                    double t1 = 1e300);

// Transition ethograms of male-female pairs: states are interactions seen from the pair
// (who acts, what), in the order of kEthogramStates.
extern const std::vector<std::string> kEthogramStates;
struct Ethogram {
  Eigen::MatrixXd counts;  // [from][to]
  Eigen::VectorXd n;       // transitions out of each state
  Eigen::MatrixXd probability() const;  // row-normalised (rows with n = 0 are 0)
};
struct Ethograms {
  Ethogram bonded, nonbonded;
};
Ethograms TransitionEthograms(const SocialInput& input, const InteractionSet& set,
                              const std::vector<PairBond>& bonds, const SocialOptions& options,
                              double t0 = -1e300, double t1 = 1e300);

struct DominanceRow {
  bird_t bird;
  double davids_score = 0;
  double elo = 0;
  int rank_davids = 0;  // 1 = most dominant
  int rank_elo = 0;
};
std::vector<DominanceRow> Dominance(const SocialInput& input, const InteractionSet& set,
                                    const SocialOptions& options, double t0 = -1e300,
                                    double t1 = 1e300);
// David's score of every bird from a wins matrix (wins[i][j]: times i beat j).
Eigen::VectorXd DavidsScores(const Eigen::MatrixXd& wins);

struct Association {
  BirdOrder order;
  Eigen::MatrixXd sri;              // simple ratio index, symmetric, zero diagonal
  Eigen::VectorXd strength;         // row sums
  Eigen::VectorXd eigenvector;      // eigenvector centrality, max 1
};
Association AssociationNetwork(const SocialInput& input, const SocialOptions& options,
                               double t0 = -1e300, double t1 = 1e300);

// Writes every output of `aviary social analyze` into `dir` (docs/social.md), counting the
// interactions of `set` (DetectInteractions of `input`) that fall in [t0, t1).
void WriteSocialAnalysis(const SocialInput& input, const InteractionSet& set,
                         const SocialOptions& options, const std::filesystem::path& dir,
                         double t0 = -1e300,
                         double t1 = 1e300);

}  // namespace aviary
