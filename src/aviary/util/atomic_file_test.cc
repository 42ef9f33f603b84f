#include "aviary/util/atomic_file.h"

#include <gtest/gtest.h>

#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

TEST(AtomicFile, AppearsOnlyAfterCommit) {
  testing::TempDir dir;
  const auto path = dir / "out.txt";
  {
    AtomicFile file(path);
    file.stream() << "hello";
    EXPECT_FALSE(std::filesystem::exists(path));
    file.Commit();
  }
  EXPECT_EQ(ReadTextFile(path), "hello");
}

TEST(AtomicFile, AbandonedWriteKeepsOldFileAndLeavesNoTemporary) {
  testing::TempDir dir;
  const auto path = dir / "out.txt";
  WriteFileAtomically(path, "old");
  try {
    AtomicFile file(path);
    file.stream() << "new but incomplete";
    throw std::runtime_error("failure half-way");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(ReadTextFile(path), "old");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST(AtomicFile, MissingDirectoryIsAnInputError) {
  testing::TempDir dir;
  EXPECT_THROW(AtomicFile(dir / "no" / "such" / "out.txt"), InputError);
}

TEST(ReadTextFile, MissingFileNamesThePath) {
  try {
    ReadTextFile("/nonexistent/aviary.toml");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/aviary.toml"), std::string::npos);
  }
}

}  // namespace
}  // namespace aviary
