#include "aviary/wild/dataset_files.h"

#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

using ::testing::HasSubstr;

using testing::ErrorOf;

TEST(WildFiles, RoundTrip) {
  testing::TempDir dir;
  WildSequence s;
  s.kind = SequenceKind::kMotion;
  s.seq_id = 7;
  s.bird = bird_t(3);
  s.start_frame = frame_t(100);
  s.end_frame = frame_t(162);
  s.start_head = {1.0 / 3.0, 2, 2.1};
  s.end_tail = {5.9, 0.1, 0.01};
  WriteSequences(dir / "sequences.csv", {s});
  const auto back = ReadSequences(dir / "sequences.csv");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].seq_id, 7);
  EXPECT_EQ(back[0].bird, bird_t(3));
  EXPECT_EQ(back[0].length(), 63);
  EXPECT_EQ(back[0].start_head, s.start_head);  // exact: shortest round-trip formatting
  EXPECT_EQ(back[0].end_tail, s.end_tail);

  WriteBirds(dir / "birds.csv", {{bird_t(0), "Pink+Yellow", Sex::kMale}, {bird_t(1), "Blue+Teal", Sex::kFemale}});
  const auto birds = ReadBirds(dir / "birds.csv");
  ASSERT_EQ(birds.size(), 2u);
  EXPECT_EQ(birds[0].name, "Pink+Yellow");
  EXPECT_EQ(birds[1].sex, Sex::kFemale);
  WriteSongs(dir / "songs.csv", {{bird_t(0), frame_t(12)}});
  ASSERT_EQ(ReadSongs(dir / "songs.csv").size(), 1u);
}

TEST(WildFiles, BadRowsAreNamed) {
  testing::TempDir dir;
  const std::string header =
      "kind,seq_id,bird_id,segment,start_frame,end_frame,start_head_x,start_head_y,start_head_z,"
      "start_tail_x,start_tail_y,start_tail_z,end_head_x,end_head_y,end_head_z,end_tail_x,"
      "end_tail_y,end_tail_z\n";
  const std::string row = "motion,1,0,0,10,20,1,1,1,1,1,1,2,2,2,2,2,2\n";
  std::ofstream(dir / "a.csv") << header << row << "motion,2,0,0,30,20,1,1,1,1,1,1,2,2,2,2,2,2\n";
  EXPECT_THAT(ErrorOf([&] { ReadSequences(dir / "a.csv"); }),
              HasSubstr("a.csv:3: end_frame 20 is before start_frame 30"));
  std::ofstream(dir / "b.csv") << header << row << row;
  EXPECT_THAT(ErrorOf([&] { ReadSequences(dir / "b.csv"); }), HasSubstr("b.csv:3: seq_id 1 appears twice"));
  std::ofstream(dir / "c.csv") << header << "flying,1,0,0,10,20,1,1,1,1,1,1,2,2,2,2,2,2\n";
  EXPECT_THAT(ErrorOf([&] { ReadSequences(dir / "c.csv"); }), HasSubstr("c.csv:2: column 'kind'"));
  std::ofstream(dir / "d.csv") << header << "motion,1,0,0,10,20,1,nan,1,1,1,1,2,2,2,2,2,2\n";
  EXPECT_THAT(ErrorOf([&] { ReadSequences(dir / "d.csv"); }),
              HasSubstr("d.csv:2: column 'start_head_y'"));
  std::ofstream(dir / "birds.csv") << "bird_id,name,sex\n0,Red+Red,male\n1,Red+Red,female\n";
  EXPECT_THAT(ErrorOf([&] { ReadBirds(dir / "birds.csv"); }), HasSubstr("birds.csv:3: name 'Red+Red'"));
}

}  // namespace
}  // namespace aviary
