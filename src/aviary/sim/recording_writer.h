// Writes a simulated recording: every camera's rendered video with its timestamps and the
// manifest that io::Recording::Open reads, plus the lossless per-view instance maps that
// score detection. All or nothing: outputs are assembled in a staging directory inside
// `out_dir` and renamed into place only when complete.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "aviary/geometry/rig.h"
#include "aviary/io/instance_io.h"
#include "aviary/sim/render.h"
#include "aviary/sim/scene.h"

namespace aviary {

enum class VideoCodec { kFfv1, kH264 };
const char* ToString(VideoCodec codec);  // "ffv1" | "h264"

struct RecordingWriteOptions {
  VideoCodec codec = VideoCodec::kFfv1;  // FFV1 (lossless, .mkv) or H.264 (.mp4)
  double fps = 40;                       // also the renderer's frame rate (overrides it)
  bool write_instances = true;           // truth/instances/<camera>.inst
  int threads = 0;                       // 0 = all cores
  // Written into the manifest as `calibration` (relative to recording/) when not empty.
  std::string calibration;
};

// Renders every frame of every camera and writes, under `out_dir`:
//   recording/camK.mkv (FFV1) or .mp4 (H.264), recording/camK_ts.txt ("<frame> <time>",
//   t = frame / fps), recording/recording.toml (manifest, docs/formats.md),
//   truth/instances/camK.inst (lossless run-length instance maps, docs/formats.md).
// Existing recording/ and truth/instances/ are replaced, only once the new ones are complete.
// Views run in parallel (TBB) and frames are streamed, a few in flight per view, so memory
// does not grow with the number of frames. Frame 0 uses its own poses as `previous`.
// Deterministic: the same inputs and seed give byte-identical videos (FFV1 and H.264, see
// h264_writer.h) and instance files at any thread count. Throws InputError (and leaves nothing
// behind) on poses with a wrong number of birds or non-finite values, bad options, an
// unwritable out_dir or a codec the OpenCV/FFmpeg build lacks.
void RenderRecording(const Rig& rig, const AviaryScene& scene,
                     const std::vector<BirdIdentity>& birds, const std::vector<FramePoses>& poses,
                     const RenderOptions& render, const RecordingWriteOptions& write,
                     std::uint64_t seed, const std::filesystem::path& out_dir);

}  // namespace aviary
