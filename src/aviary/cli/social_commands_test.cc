// `aviary social analyze` end to end on a simulated session, and its GraphML files read by
// networkx (Debian's python3-networkx), as a user of igraph, networkx or Gephi would.
#include <cstdlib>
#include <fstream>

#include <gmock/gmock.h>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "aviary/util/atomic_file.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

int Shell(const std::string& command) {
  const int raw = std::system(command.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

TEST(SocialCli, AnalyzesASimulatedSessionAndNetworkxReadsTheGraphs) {
  testing::TempDir dir;
  const std::string aviary = AVIARY_CLI_PATH;
  ASSERT_EQ(Shell(fmt::format("'{}' -q simulate --seed 2 --duration 300 --no-render --out '{}'",
                            aviary, (dir / "d").string())),
            0);
  ASSERT_EQ(Shell(fmt::format("'{}' -q social analyze --dataset '{}' --out '{}' --window 100 > '{}'",
                            aviary, (dir / "d").string(), (dir / "s").string(),
                            (dir / "log.txt").string())),
            0);
  EXPECT_THAT(ReadTextFile(dir / "log.txt"), HasSubstr("15 birds"));
  for (const char* name : {"events.csv", "approach.csv", "leave.csv", "song.csv", "stay.csv",
                           "pair_bonds.csv", "ethogram_bonded.csv", "ethogram_nonbonded.csv",
                           "ethogram_difference.csv", "dominance.csv", "association.csv",
                           "network_stats.csv", "interactions.graphml", "association.graphml",
                           "options.toml", "windows.csv", "windows/w0002/approach.csv"}) {
    EXPECT_TRUE(fs::exists(dir / "s" / name)) << name;
  }
  // networkx: 15 nodes with names and sexes; every approach count of approach.csv is the
  // 'approach' attribute of its edge; the association weights are the SRI matrix.
  const std::string script = R"PY(
import csv, sys, networkx as nx
out = sys.argv[1]
g = nx.read_graphml(out + "/interactions.graphml")
assert g.is_directed() and g.number_of_nodes() == 15, g
names = {d["name"]: n for n, d in g.nodes(data=True)}
rows = list(csv.reader(open(out + "/approach.csv")))
header, checked = rows[0][1:], 0
for row in rows[1:]:
    for name, value in zip(header, row[1:]):
        if int(value) > 0:
            e = g.edges[names[row[0]], names[name]]
            assert abs(e["approach"] - int(value)) < 1e-9, (row[0], name, e, value)
            checked += 1
a = nx.read_graphml(out + "/association.graphml")
assert not a.is_directed() and a.number_of_nodes() == 15
sri = list(csv.reader(open(out + "/association.csv")))
names_a = {d["name"]: n for n, d in a.nodes(data=True)}
for row in sri[1:]:
    for name, value in zip(sri[0][1:], row[1:]):
        if float(value) > 0:
            assert abs(a.edges[names_a[row[0]], names_a[name]]["weight"] - float(value)) < 1e-12
sexes = sorted(d["sex"] for _, d in g.nodes(data=True))
assert sexes.count("male") == 6 and sexes.count("female") == 9, sexes
print("checked", checked, "approach edges")
assert checked > 10
)PY";
  { std::ofstream(dir / "check.py") << script; }
  EXPECT_EQ(Shell(fmt::format("/usr/bin/python3 '{}' '{}' > '{}' 2>&1", (dir / "check.py").string(),
                            (dir / "s").string(), (dir / "py.txt").string())),
            0)
      << ReadTextFile(dir / "py.txt");
}

TEST(SocialCli, BadInputNamesTheRowAndWritesNothing) {
  testing::TempDir dir;
  const std::string aviary = AVIARY_CLI_PATH;
  ASSERT_EQ(Shell(fmt::format("'{}' -q simulate --seed 2 --duration 30 --no-render --out '{}'",
                            aviary, (dir / "d").string())),
            0);
  // An unknown bird in songs.csv.
  std::ofstream(dir / "d" / "songs.csv", std::ios::app) << "77,10\n";
  EXPECT_EQ(Shell(fmt::format("'{}' social analyze --dataset '{}' --out '{}' 2> '{}'", aviary,
                            (dir / "d").string(), (dir / "s").string(), (dir / "err.txt").string())),
            2);
  EXPECT_THAT(ReadTextFile(dir / "err.txt"), HasSubstr("songs.csv"));
  EXPECT_THAT(ReadTextFile(dir / "err.txt"), HasSubstr("77"));
  EXPECT_FALSE(fs::exists(dir / "s"));
  EXPECT_EQ(Shell(fmt::format("'{}' social analyze --dataset '{}' --out '{}' --window 5parsecs 2> '{}'",
                            aviary, (dir / "d").string(), (dir / "t").string(),
                            (dir / "err.txt").string())),
            2);
  EXPECT_THAT(ReadTextFile(dir / "err.txt"), HasSubstr("--window '5parsecs'"));
}

}  // namespace
}  // namespace aviary
