// FFmpeg's Matroska muxer stamps every file with random SegmentUID and TrackUID values (it
// does so unless the muxer's bitexact flag is set, which OpenCV's VideoWriter cannot set), so
// two identical renders would give different bytes. This rewrites those UIDs in place with
// values derived from a seed and recomputes the CRC-32 elements that cover them. Sizes do not
// change; the video data is not touched.
#pragma once

#include <cstdint>
#include <filesystem>

namespace aviary {

// Throws InputError if `path` cannot be read or written, InternalError if it is not the
// Matroska layout FFmpeg writes (sized Segment with Info/Tracks/Tags children).
void MakeMatroskaUidsDeterministic(const std::filesystem::path& path, std::uint64_t seed);

}  // namespace aviary
