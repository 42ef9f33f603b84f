// The WILD dataset from the simulator's truth, made the way the paper's annotators made it:
// a stationary sequence from landing to take-off (small moves under 10 cm stay inside it),
// a motion sequence between two stationary ones (from the take-off frame, which is the
// previous stationary sequence's end frame, to the landing frame, the next one's start).
#pragma once

#include <vector>

#include "aviary/sim/behaviour.h"
#include "aviary/wild/dataset_files.h"

namespace aviary {

// Stationary sequences cut by the session's start or end are kept (an annotator of a 15 min
// segment annotates the birds already perched at its start); motion sequences cut by them
// are dropped (their end point is unknown). seq_ids count from 0 in order of start frame,
// then bird.
std::vector<WildSequence> DeriveWildSequences(const std::vector<FramePoses>& poses,
                                              const std::vector<TruePeriod>& periods,
                                              int segment = 0);

// Songs: one row per frame at which a bird starts singing.
std::vector<WildSong> DeriveSongs(const std::vector<FramePoses>& poses);

}  // namespace aviary
