// SocialInput from WILD annotations (stationary sequences and songs). Header-only glue kept
// in social so that every producer of annotations (the WILD loader, the simulator's truth)
// builds the input the same way.
#pragma once

#include <string>
#include <vector>

#include "aviary/social/social.h"

namespace aviary {

// `Sequence` is any type with the fields of WildSequence; `is_stationary(s)` picks the
// stationary ones, `source_of(s)` names each for messages.
template <typename Sequence, typename IsStationary, typename SourceOf>
std::vector<StationaryPeriod> PeriodsFromSequences(const std::vector<Sequence>& sequences,
                                                   IsStationary is_stationary,
                                                   SourceOf source_of) {
  std::vector<StationaryPeriod> periods;
  for (const auto& s : sequences) {
    if (!is_stationary(s)) continue;
    StationaryPeriod p;
    p.bird = s.bird;
    p.start = s.start_frame;
    p.end = s.end_frame;
    // The body centre: midway between head and tail.
    p.start_position = (s.start_head + s.start_tail) / 2;
    p.end_position = (s.end_head + s.end_tail) / 2;
    p.source = source_of(s);
    periods.push_back(p);
  }
  return periods;
}

}  // namespace aviary
