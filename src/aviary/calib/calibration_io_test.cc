#include "aviary/calib/calibration_io.h"

#include <gtest/gtest.h>

#include <random>

#include "aviary/geometry/synthetic_rig.h"
#include "aviary/util/atomic_file.h"
#include "aviary/util/error.h"
#include "aviary/util/testing.h"

namespace aviary {
namespace {

// An 8-camera rig with different intrinsics per camera (as a real calibration has).
Rig EightCameraRig(bool with_k3) {
  const Rig box = MakeBoxRig();
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  std::vector<Camera> cameras;
  for (const Camera& c : box.cameras()) {
    Intrinsics in = c.intrinsics();
    in.fx += 15 * jitter(rng);
    in.fy = in.fx * (1 + 0.002 * jitter(rng));
    in.cx += 8 * jitter(rng);
    in.cy += 8 * jitter(rng);
    in.distortion = {-0.18 + 0.03 * jitter(rng), 0.07 * jitter(rng), 1e-3 * jitter(rng),
                     1e-3 * jitter(rng), with_k3 ? 0.01 * jitter(rng) : 0.0};
    cameras.emplace_back(c.name(), in, c.cam_from_world());
  }
  return Rig(std::move(cameras));
}

std::vector<Eigen::Vector3d> RandomAviaryPoints(int n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> ux(0.0, 6.0), uy(0.0, 2.4), uz(0.0, 2.4);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) points.emplace_back(ux(rng), uy(rng), uz(rng));
  return points;
}

// Largest pixel difference between two rigs over points that the first rig's camera sees.
double MaxPixelDifference(const Rig& a, const Rig& b, const std::vector<Eigen::Vector3d>& points,
                          int* compared = nullptr) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0;
  int n = 0;
  for (std::size_t c = 0; c < a.size(); ++c) {
    EXPECT_EQ(a.cameras()[c].name(), b.cameras()[c].name());
    for (const auto& x : points) {
      if (!a.cameras()[c].Sees(x)) continue;
      const auto pa = a.cameras()[c].Project(x);
      const auto pb = b.cameras()[c].Project(x);
      if (!pb) return INFINITY;
      worst = std::max(worst, (*pa - *pb).norm());
      ++n;
    }
  }
  if (compared) *compared = n;
  return worst;
}

TEST(CalibrationIo, KalibrThroughAniposeAndOpenCvAndBackProjectsIdentically) {
  testing::TempDir dir;
  const Rig original = EightCameraRig(/*with_k3=*/false);
  WriteCalibration(original, dir / "camchain.yaml", CalibrationFormat::kKalibr);
  const Rig kalibr = ReadCalibration(dir / "camchain.yaml");
  ASSERT_EQ(kalibr.size(), 8u);
  const auto points = RandomAviaryPoints(1000);
  int compared = 0;
  EXPECT_LE(MaxPixelDifference(original, kalibr, points, &compared), 1e-6);
  EXPECT_GT(compared, 2000);  // every point is seen by at least two of the eight cameras

  WriteCalibration(kalibr, dir / "rig.toml", CalibrationFormat::kAnipose);
  WriteCalibration(kalibr, dir / "rig.yml", CalibrationFormat::kOpenCv);
  const Rig anipose = ReadCalibration(dir / "rig.toml");
  const Rig opencv = ReadCalibration(dir / "rig.yml");
  EXPECT_EQ(DetectCalibrationFormat(dir / "rig.yml"), CalibrationFormat::kOpenCv);
  EXPECT_EQ(DetectCalibrationFormat(dir / "camchain.yaml"), CalibrationFormat::kKalibr);
  EXPECT_LE(MaxPixelDifference(kalibr, anipose, points), 1e-6);
  EXPECT_LE(MaxPixelDifference(kalibr, opencv, points), 1e-6);

  // ... and back: anipose -> Kalibr, OpenCV -> Kalibr, anipose -> OpenCV -> anipose.
  WriteCalibration(anipose, dir / "back1-camchain.yaml", CalibrationFormat::kKalibr);
  WriteCalibration(opencv, dir / "back2-camchain.yaml", CalibrationFormat::kKalibr);
  WriteCalibration(anipose, dir / "via.yml", CalibrationFormat::kOpenCv);
  WriteCalibration(ReadCalibration(dir / "via.yml"), dir / "back3.toml", CalibrationFormat::kAnipose);
  for (const char* name : {"back1-camchain.yaml", "back2-camchain.yaml", "back3.toml"}) {
    EXPECT_LE(MaxPixelDifference(kalibr, ReadCalibration(dir / name), points), 1e-6) << name;
  }
}

TEST(CalibrationIo, ReadsAHandWrittenKalibrChainWithTcnCnm1) {
  const std::string text = R"(cam0:
  cam_overlaps: [1]
  camera_model: pinhole
  distortion_coeffs: [-0.28, 0.07, 0.0002, 1.7e-05]
  distortion_model: radtan
  intrinsics: [461.6, 460.3, 366.2, 248.4]
  resolution: [752, 480]
  rostopic: /cam0/image_raw
cam1:
  T_cn_cnm1:
  - [0.99998, -0.00231, -0.00572, -0.11007]
  - [0.00231, 0.99999, 0.00044, 0.00039]
  - [0.00572, -0.00046, 0.99998, -0.00085]
  - [0.0, 0.0, 0.0, 1.0]
  cam_overlaps: [0]
  camera_model: pinhole
  distortion_coeffs: [-0.28, 0.07, -0.0001, -5.0e-05]
  distortion_model: radtan
  intrinsics: [460.1, 459.1, 378.5, 255.6]
  resolution: [752, 480]
  rostopic: /cam1/image_raw
)";
  const Rig rig = ParseKalibr(text, "euroc.yaml");
  ASSERT_EQ(rig.size(), 2u);
  EXPECT_EQ(rig.cameras()[1].name(), "cam1");
  EXPECT_NEAR(rig.cameras()[0].CentreInWorld().norm(), 0.0, 1e-12);
  // cam1 sits about 11 cm to the side of cam0 (the EuRoC stereo baseline).
  EXPECT_NEAR((rig.cameras()[1].CentreInWorld() - rig.cameras()[0].CentreInWorld()).norm(), 0.110,
              0.001);
  EXPECT_DOUBLE_EQ(rig.cameras()[1].intrinsics().fx, 460.1);
}

TEST(CalibrationIo, ReadsOpenCvSingleCameraCalibrationFromSharedData) {
  const Rig rig = ReadCalibration(testing::SharedDataDir() / "opencv-calib" / "left_intrinsics.yml");
  ASSERT_EQ(rig.size(), 1u);
  const Intrinsics& in = rig.cameras()[0].intrinsics();
  EXPECT_EQ(rig.cameras()[0].name(), "left_intrinsics");
  EXPECT_EQ(in.width, 640);
  EXPECT_EQ(in.height, 480);
  EXPECT_NEAR(in.fx, 535.916, 1e-3);
  EXPECT_NEAR(in.cx, 342.283, 1e-3);
  EXPECT_NEAR(in.cy, 235.571, 1e-3);
  EXPECT_NEAR(in.distortion[0], -0.26637, 1e-5);
  EXPECT_NEAR(in.distortion[4], 0.23839, 1e-5);
}

void ExpectInputError(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    for (const auto& part : parts) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "message: " << e.what() << "\nmissing: " << part;
    }
  }
}

TEST(CalibrationIo, NanFocalLengthNamesCameraAndFieldInEveryFormat) {
  testing::TempDir dir;
  const Rig rig = EightCameraRig(false);
  WriteCalibration(rig, dir / "camchain.yaml", CalibrationFormat::kKalibr);
  WriteCalibration(rig, dir / "rig.toml", CalibrationFormat::kAnipose);
  WriteCalibration(rig, dir / "rig.yml", CalibrationFormat::kOpenCv);
  const auto fx = fmt::format("{}", rig.cameras()[3].intrinsics().fx);
  auto replace_once = [](std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  // Kalibr: intrinsics: [fx, ...] of cam3.
  {
    const std::string text = ReadTextFile(dir / "camchain.yaml");
    const auto cam3 = text.find("cam3:");
    const auto at = text.find("intrinsics: [", cam3) + 13;
    const auto comma = text.find(',', at);
    WriteFileAtomically(dir / "nan-camchain.yaml", text.substr(0, at) + ".nan" + text.substr(comma));
    ExpectInputError([&] { ReadCalibration(dir / "nan-camchain.yaml"); },
                     {"nan-camchain.yaml", "camera 'cam3'", "fx", "intrinsics", "finite positive"});
  }
  {
    const std::string text = ReadTextFile(dir / "rig.toml");
    const auto cam3 = text.find("[cam_3]");
    const auto at = text.find("matrix = [", cam3);
    const auto open = text.find('[', at + 10) + 1;
    const auto comma = text.find(',', open);
    WriteFileAtomically(dir / "nan.toml", text.substr(0, open) + " nan" + text.substr(comma));
    ExpectInputError([&] { ReadCalibration(dir / "nan.toml"); },
                     {"nan.toml", "camera 'cam3 [cam_3]'", "fx", "'matrix'"});
  }
  {
    // OpenCV YAML: the first entry of cam3's camera_matrix data.
    const std::string text = ReadTextFile(dir / "rig.yml");
    const auto cam3 = text.find("name: cam3");
    const auto at = text.find("data: [", text.find("camera_matrix", cam3)) + 7;
    const auto comma = text.find(',', at);
    WriteFileAtomically(dir / "nan.yml", text.substr(0, at) + " .nan" + text.substr(comma));
    ExpectInputError([&] { ReadCalibration(dir / "nan.yml"); },
                     {"nan.yml", "camera 'cam3'", "fx", "camera_matrix"});
  }
  (void)replace_once;
}

TEST(CalibrationIo, BadRotationsDuplicatesAndMissingKeysAreNamed) {
  const std::string good = R"(cam0:
  T_cam_imu:
  - [1, 0, 0, 0]
  - [0, 1, 0, 0]
  - [0, 0, 1, 0]
  - [0, 0, 0, 1]
  intrinsics: [500, 500, 320, 240]
  distortion_coeffs: [0, 0, 0, 0]
  resolution: [640, 480]
)";
  EXPECT_NO_THROW(ParseKalibr(good, "g.yaml"));
  std::string skewed = good;
  skewed.replace(skewed.find("[1, 0, 0, 0]"), 12, "[1.1, 0, 0, 0]");
  ExpectInputError([&] { ParseKalibr(skewed, "s.yaml"); },
                   {"s.yaml", "camera 'cam0'", "T_cam_imu", "not a rotation matrix"});
  std::string mirrored = good;
  mirrored.replace(mirrored.find("[1, 0, 0, 0]"), 12, "[-1, 0, 0, 0]");
  ExpectInputError([&] { ParseKalibr(mirrored, "m.yaml"); }, {"det = -1"});
  std::string missing = good;
  missing.replace(missing.find("  resolution: [640, 480]\n"), 25, "");
  ExpectInputError([&] { ParseKalibr(missing, "k.yaml"); },
                   {"k.yaml", "camera 'cam0'", "missing key 'resolution'"});
  const std::string duplicated = good + "\n" + [&] {
    std::string second = good;
    second.replace(0, 4, "cam1");
    return second + "  rostopic: /cam0/image_raw\n";
  }();
  ExpectInputError([&] { ParseKalibr(duplicated, "d.yaml"); }, {"duplicate camera name 'cam0'"});
  ExpectInputError([&] { ParseKalibr("cam0: [1, 2\n", "broken.yaml"); },
                   {"broken.yaml", "invalid YAML"});
  ExpectInputError([&] { ParseAnipose("[cam_0]\nname = \"a\"\nsize = [640, 480\n", "b.toml"); },
                   {"b.toml:3", "invalid TOML"});
  ExpectInputError(
      [&] {
        ParseAnipose("[cam_0]\nname=\"a\"\nsize=[640,480]\nmatrix=[[500,0,320],[0,-5,240],[0,0,1]]\n"
                     "distortions=[0,0,0,0,0]\nrotation=[0,0,0]\ntranslation=[0,0,0]\n",
                     "neg.toml");
      },
      {"neg.toml", "camera 'a [cam_0]'", "focal length fy is -5", "'matrix'"});
  ExpectInputError([&] { ParseOpenCvYaml("%YAML:1.0\n---\nfoo: 1\n", "o.yml"); },
                   {"o.yml", "expected a 'cameras' sequence"});
}

TEST(CalibrationIo, KalibrCannotHoldK3AndNothingIsWritten) {
  testing::TempDir dir;
  WriteFileAtomically(dir / "camchain.yaml", "keep me\n");
  const Rig rig = EightCameraRig(/*with_k3=*/true);
  ExpectInputError([&] { WriteCalibration(rig, dir / "camchain.yaml", CalibrationFormat::kKalibr); },
                   {"k3", "Kalibr"});
  EXPECT_EQ(ReadTextFile(dir / "camchain.yaml"), "keep me\n");
  // The other two formats carry k3.
  WriteCalibration(rig, dir / "k3.toml", CalibrationFormat::kAnipose);
  EXPECT_LE(MaxPixelDifference(rig, ReadCalibration(dir / "k3.toml"), RandomAviaryPoints(200)), 1e-6);
}

TEST(CalibrationIo, AniposeOfAnotherAviaryVersionIsRefused) {
  std::string text = FormatAnipose(MakeBoxRig());
  EXPECT_NO_THROW(ParseAnipose(text, "v1.toml"));
  text.replace(text.find("aviary_format_version = 1"), 25, "aviary_format_version = 7");
  ExpectInputError([&] { ParseAnipose(text, "v7.toml"); },
                   {"v7.toml", "aviary_format_version 7 is not supported"});
}

TEST(CalibrationIo, FormatNamesAndExtensions) {
  EXPECT_EQ(ParseCalibrationFormat("Kalibr"), CalibrationFormat::kKalibr);
  EXPECT_THROW(ParseCalibrationFormat("colmap"), InputError);
  EXPECT_EQ(OutputCalibrationFormat("a/camchain-imucam.yaml"), CalibrationFormat::kKalibr);
  EXPECT_EQ(OutputCalibrationFormat("a/rig.yml"), CalibrationFormat::kOpenCv);
  EXPECT_EQ(OutputCalibrationFormat("a/calibration.toml"), CalibrationFormat::kAnipose);
  EXPECT_THROW(OutputCalibrationFormat("a/rig.json"), InputError);
}

}  // namespace
}  // namespace aviary
