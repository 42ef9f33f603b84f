#include "aviary/reconstruct/candidates.h"

#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "aviary/util/atomic_file.h"
#include "aviary/util/testing.h"

namespace aviary {
using testing::ErrorOf;
using testing::TempDir;
namespace {

std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(Candidates, RoundTripKeepsEmptyFramesAndExactNumbers) {
  TempDir dir;
  std::vector<CandidateFrame> frames(4);
  for (int i = 0; i < 4; ++i) frames[i].frame = frame_t(10 + i);
  frames[0].candidates.push_back({{1.0 / 3, 2.5, 0.1}, 120, {0.1, 0.05, 0.07}});
  frames[0].candidates.push_back({{5.9, 0.2, 2.3}, 1, {0, 0, 0}});
  frames[3].candidates.push_back({{3, 1.2, 1.1}, 7, {0.2, 0.2, 0.1}});
  WriteCandidates(dir.path() / "c.csv", frames);
  EXPECT_EQ(ReadCandidates(dir.path() / "c.csv"), frames);
}

TEST(Candidates, TheWeakPointsColumnRoundTripsAndIsChecked) {
  TempDir dir;
  std::vector<CandidateFrame> frames(2);
  for (int i = 0; i < 2; ++i) frames[i].frame = frame_t(i);
  frames[0].candidates.push_back({{1, 2, 1}, 120, {0.1, 0.05, 0.07}, 30});
  frames[1].candidates.push_back({{1, 2, 1.01}, 90, {0.1, 0.05, 0.07}, 0});
  WriteCandidates(dir.path() / "w.csv", frames);  // a weak point: the column is written
  EXPECT_NE(Slurp(dir.path() / "w.csv").find("extent_z,weak_points\n"),
            std::string::npos);
  EXPECT_EQ(ReadCandidates(dir.path() / "w.csv"), frames);
  frames[0].candidates[0].weak_points = 0;  // none: the 8-column file of before
  WriteCandidates(dir.path() / "s.csv", frames);
  EXPECT_EQ(Slurp(dir.path() / "s.csv").find("weak_points"), std::string::npos);
  EXPECT_EQ(ReadCandidates(dir.path() / "s.csv"), frames);
  auto write = [&](const std::string& text) {
    WriteFileAtomically(dir.path() / "c.csv", text);
    return ErrorOf([&] { ReadCandidates(dir.path() / "c.csv"); });
  };
  const std::string head =
      "# aviary-candidates 1 frames 0 5\n"
      "frame,x,y,z,n_points,extent_x,extent_y,extent_z,weak_points\n";
  EXPECT_EQ(write(head + "0,1,2,1,3,0,0,0,3\n# end\n"), "(no error)");
  EXPECT_NE(write(head + "0,1,2,1,3,0,0,0,4\n# end\n")
                .find("c.csv:3: 'weak_points' must be in 0..n_points"),
            std::string::npos);
  EXPECT_NE(write(head + "0,1,2,1,3,0,0,0,1.5\n# end\n").find("must be integers"),
            std::string::npos);
  EXPECT_NE(write(head + "0,1,2,1,3,0,0,0\n# end\n").find("expected 9 fields"),
            std::string::npos);
}

TEST(Candidates, BadFilesNameTheLine) {
  TempDir dir;
  auto write = [&](const std::string& text) {
    WriteFileAtomically(dir.path() / "c.csv", text);
    return ErrorOf([&] { ReadCandidates(dir.path() / "c.csv"); });
  };
  const std::string head =
      "# aviary-candidates 1 frames 0 5\nframe,x,y,z,n_points,extent_x,extent_y,extent_z\n";
  EXPECT_EQ(write(head + "# end\n"), "(no error)");  // a valid file with no candidates
  EXPECT_NE(write(head + "0,1,2,nan,3,0,0,0\n# end\n").find("c.csv:3: field 'z' is 'nan'"),
            std::string::npos);
  EXPECT_NE(write(head + "3,1,2,1,3,0,0,0\n2,1,2,1,3,0,0,0\n# end\n").find(":4: frame 2 comes after"),
            std::string::npos);
  EXPECT_NE(write(head + "9,1,2,1,3,0,0,0\n# end\n").find("outside the declared range"),
            std::string::npos);
  EXPECT_NE(write(head + "1,1,2,1,3,0,0,0\n").find("truncated"), std::string::npos);
  EXPECT_NE(write(head + "1,1,2,1\n# end\n").find("expected 8 fields"), std::string::npos);
  EXPECT_NE(write("# aviary-candidates 2 frames 0 5\n").find("version"), std::string::npos);
  EXPECT_NE(write("frame,x\n").find("not a candidates file"), std::string::npos);
  EXPECT_NE(write("").find("empty file"), std::string::npos);
}

}  // namespace
}  // namespace aviary

namespace aviary {
namespace {

TEST(Candidates, MergeNearbyJoinsFragmentsOfOneCloudOnly) {
  std::vector<Candidate> c = {
      {{1.00, 1, 1}, 300, {0.10, 0.06, 0.05}},  // a bird...
      {{1.06, 1, 1}, 100, {0.04, 0.04, 0.04}},  // ... and a fragment of it, 6 cm away
      {{1.20, 1, 1}, 250, {0.10, 0.06, 0.05}},  // a neighbour 20 cm away
  };
  const auto merged = MergeNearbyCandidates(c, 0.08);
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_EQ(merged[0].n_points, 400);
  EXPECT_NEAR(merged[0].position_in_world.x(), (1.00 * 300 + 1.06 * 100) / 400, 1e-12);
  EXPECT_NEAR(merged[0].extent.x(), 1.08 - 0.95, 1e-12);  // union of the two boxes
  EXPECT_EQ(merged[1].n_points, 250);
  c[1].weak_points = 40;  // the fragment's weak points stay counted in the merge
  c[0].weak_points = 10;
  EXPECT_EQ(MergeNearbyCandidates(c, 0.08)[0].weak_points, 50);
  EXPECT_EQ(MergeNearbyCandidates(c, 0).size(), 3u);
  EXPECT_EQ(MergeNearbyCandidates(c, 0.5).size(), 1u);
}

}  // namespace
}  // namespace aviary
