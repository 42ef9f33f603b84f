#include "aviary/track/tracks_io.h"

#include <gtest/gtest.h>

#include <fstream>

#include "aviary/util/atomic_file.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

using testing::ErrorOf;
using testing::TempDir;

std::vector<Track> TwoTracks() {
  std::vector<Track> tracks(2);
  for (int k = 0; k < 2; ++k) {
    tracks[k].id = track_t(5 - 3 * k);
    for (int f = 0; f < 4; ++f) {
      TrackPoint p;
      p.frame = frame_t(10 * k + f);
      p.position = {1.0 + 0.1 * f, 0.5 + k, 1.0 / 3};
      p.velocity = {4.0, 0, -0.125};
      p.filled = f == 2;
      p.n_points = p.filled ? 0 : 12 + f;
      p.extent = p.filled ? 0 : 0.07;
      tracks[k].points.push_back(p);
    }
  }
  return tracks;
}

TEST(TracksIo, RoundTripsExactly) {
  TempDir dir;
  const auto tracks = TwoTracks();
  WriteTracks(dir / "tracks.csv", tracks, 40);
  const TracksFile file = ReadTracks(dir / "tracks.csv");
  EXPECT_EQ(file.fps, 40);
  EXPECT_EQ(file.tracks, tracks);
  const std::string text = ReadTextFile(dir / "tracks.csv");
  EXPECT_EQ(text.substr(0, text.find('\n')), "# aviary-tracks 1 fps 40");
  EXPECT_NE(text.find("\n2,0.05,5,1.2,0.5,"), std::string::npos);  // frame,time,track_id
}

TEST(TracksIo, RefusesBrokenFiles) {
  TempDir dir;
  WriteTracks(dir / "ok.csv", TwoTracks(), 40);
  const std::string ok = ReadTextFile(dir / "ok.csv");
  const auto error_for = [&](const std::string& text) {
    WriteFileAtomically(dir / "bad.csv", text);
    return ErrorOf([&] { ReadTracks(dir / "bad.csv"); });
  };
  EXPECT_NE(error_for("").find("not a tracks file"), std::string::npos);
  EXPECT_NE(error_for("# aviary-tracks 2 fps 40\n").find("version"), std::string::npos);
  EXPECT_NE(error_for(ok.substr(0, ok.size() - 6)).find("truncated"), std::string::npos);
  std::string nan = ok;
  nan.replace(nan.find("1.2,"), 3, "nan");
  EXPECT_NE(error_for(nan).find(":5:"), std::string::npos);  // the line of the bad row
  std::string gap = ok;
  gap.replace(gap.find("\n1,0.025,5"), 10, "\n7,0.175,5");
  EXPECT_NE(error_for(gap).find("consecutive"), std::string::npos);
  EXPECT_EQ(ErrorOf([&] { ReadTracks(dir / "missing.csv"); }).find("(no error)"),
            std::string::npos);
}

TEST(TracksIo, AcceptsIdentityColumns) {
  TempDir dir;
  WriteTracks(dir / "t.csv", TwoTracks(), 40);
  std::string text = ReadTextFile(dir / "t.csv"), out;
  std::size_t pos = 0;
  int line = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    std::string l = text.substr(pos, nl - pos);
    if (line == 1) l += ",bird_id,id_prob";
    if (line > 1 && l[0] != '#') l += ",3,0.9";
    out += l + "\n";
    pos = nl + 1;
    ++line;
  }
  WriteFileAtomically(dir / "ids.csv", out);
  EXPECT_EQ(ReadTracks(dir / "ids.csv").tracks, TwoTracks());
}

}  // namespace
}  // namespace aviary
