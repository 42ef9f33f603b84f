#include "aviary/util/options.h"

#include <CLI/CLI.hpp>
#include <gtest/gtest.h>

#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

struct ExampleOptions {
  int width = 960;
  double eps = 0.02;
  bool no_render = false;
  std::string method = "pointcloud";
  std::filesystem::path out;
  std::vector<double> range = {0.2, 20.0};
};

struct Fixture {
  ExampleOptions options;
  OptionRegistry registry{"example"};
  CLI::App app{"example"};
  Fixture() {
    registry.Add("render.width", &options.width, "render width in pixels", "--width");
    registry.Add("eps", &options.eps, "DBSCAN radius (m)");
    registry.Add("no_render", &options.no_render, "truth only");
    registry.Add("method", &options.method, "reconstruction method");
    registry.Required(registry.Add("out", &options.out, "output directory"));
    registry.Add("range", &options.range, "depth range (m)");
    registry.BindToCli(app);
  }
  void Parse(std::vector<std::string> args) {
    std::reverse(args.begin(), args.end());
    app.parse(args);
    registry.Finalize();
  }
};

TEST(OptionRegistry, FlagsWinOverConfigWhichWinsOverDefaults) {
  testing::TempDir dir;
  WriteFileAtomically(dir / "c.toml", "eps = 0.05\nmethod = \"stereo\"\n[render]\nwidth = 480\n");
  Fixture f;
  f.Parse({"--config", (dir / "c.toml").string(), "--eps", "0.1", "--out", "x"});
  EXPECT_EQ(f.options.width, 480);  // from config
  EXPECT_DOUBLE_EQ(f.options.eps, 0.1);  // flag wins
  EXPECT_EQ(f.options.method, "stereo");
  EXPECT_EQ(f.options.out, "x");
  EXPECT_FALSE(f.options.no_render);
}

TEST(OptionRegistry, EffectiveOptionsRoundTripAsConfig) {
  testing::TempDir dir;
  Fixture f;
  f.Parse({"--width", "640", "--no-render", "--out", "o", "--range", "1,2.5"});
  f.registry.WriteEffective(dir / "eff.toml");
  Fixture g;
  g.Parse({"--config", (dir / "eff.toml").string()});
  EXPECT_EQ(g.options.width, 640);
  EXPECT_TRUE(g.options.no_render);
  EXPECT_EQ(g.options.out, "o");
  ASSERT_EQ(g.options.range.size(), 2u);
  EXPECT_DOUBLE_EQ(g.options.range[1], 2.5);
}

TEST(OptionRegistry, UnknownKeyWrongTypeAndMissingRequiredAreNamed) {
  testing::TempDir dir;
  WriteFileAtomically(dir / "bad.toml", "epss = 1.0\n");
  Fixture f;
  try {
    f.Parse({"--config", (dir / "bad.toml").string(), "--out", "x"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown option 'epss'"), std::string::npos) << e.what();
  }
  WriteFileAtomically(dir / "type.toml", "\n\nmethod = 3\n");
  Fixture g;
  try {
    g.Parse({"--config", (dir / "type.toml").string(), "--out", "x"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("type.toml:3: option 'method' must be a string"),
              std::string::npos)
        << e.what();
  }
  Fixture h;
  try {
    h.Parse({});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--out is required"), std::string::npos) << e.what();
  }
}

TEST(OptionRegistry, MarkdownListsEveryOption) {
  Fixture f;
  const std::string md = f.registry.ToMarkdown();
  EXPECT_NE(md.find("| `--width` | `render.width` | `960` |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `--out` | `out` | (required) |"), std::string::npos) << md;
}

}  // namespace
}  // namespace aviary
