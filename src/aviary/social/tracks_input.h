// Stationary periods from identity-labelled tracks (the pipeline's own output once
// identities exist): the same SocialInput as the WILD annotations give.
#pragma once

#include <filesystem>

#include "aviary/social/social.h"

namespace aviary {

struct TrackStationaryOptions {
  // A bird is stationary while its speed (over +-smoothing_s) stays under max_speed_mps
  // for at least min_duration_s.
  double max_speed_mps = 0.3;
  double smoothing_s = 0.25;
  double min_duration_s = 1.0;
};

// Reads a tracks CSV (DESIGN §3: frame,...,x,y,z,...,bird_id; rows with bird_id < 0 are
// unidentified and skipped) and returns its stationary periods, named "FILE:line".
std::vector<StationaryPeriod> StationaryPeriodsFromTracks(const std::filesystem::path& path,
                                                          double fps,
                                                          const TrackStationaryOptions& options);

}  // namespace aviary
