// The simulated aviary's static geometry and its birds: what the behaviour model moves
// and the renderer draws. World frame as everywhere (DESIGN §2): metres, origin at a floor
// corner, x along the 6 m length, y across, z up.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "aviary/geometry/occluders.h"
#include "aviary/util/ids.h"
#include "aviary/wild/dataset_files.h"

namespace aviary {

struct Cylinder {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // axis end points
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.01;
};

struct AxisBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
};

enum class PerchKind { kCentral, kSide };

struct Perch {
  Cylinder bar;  // horizontal
  PerchKind kind = PerchKind::kCentral;
};

struct AviaryGeometryOptions {
  Eigen::Vector3d size{6.0, 2.4, 2.4};
  // 12 central perches 0.4 m below the ceiling, in 2 rows of 6 along x (the paper's layout).
  int central_perches = 12;
  double central_drop = 0.4;
  double central_length = 0.7;
  // 8 side perches 0.5 m below the ceiling, 4 on each long wall.
  int side_perches = 8;
  double side_drop = 0.5;
  double side_length = 0.7;
  double perch_radius = 0.012;
  // Vertical poles, floor to ceiling, holding the central perches (occluders).
  bool poles = true;
  double pole_radius = 0.03;
  // Food and water trays on the floor.
  int trays = 2;
};

struct AviaryScene {
  Eigen::Vector3d size{6.0, 2.4, 2.4};
  std::vector<Perch> perches;
  std::vector<Cylinder> poles;
  std::vector<AxisBox> trays;
};

AviaryScene MakeReferenceAviary(const AviaryGeometryOptions& options = {});

// The scene's fixed structures that can hide a bird from a camera, as the reconstruction
// reads them (`aviary simulate` writes them to DATASET/occluders.toml): every pole and perch
// as a capsule of its radius, every tray as a box.
Occluders SceneOccluders(const AviaryScene& scene);

enum class BirdState { kPerched, kFlying, kHopping, kFloor };
const char* ToString(BirdState state);  // "perched" | "flying" | "hopping" | "floor"

struct BirdIdentity {
  bird_t id;
  Sex sex = Sex::kFemale;
  std::string left_band, right_band;  // colours: blue, teal, green, pink, red, yellow
  double body_length = 0.17;          // head centre to tail tip, metres (males ~0.19)
  std::string name() const;           // "Pink+Yellow" (left+right, capitalised)
};

// `birds` birds of which `males` are male (ids 0..males-1), each with a unique ordered pair
// of distinct band colours drawn with `seed`.
std::vector<BirdIdentity> MakeFlock(int birds, int males, std::uint64_t seed);

// One bird at one frame.
struct BirdPose {
  Eigen::Vector3d head = Eigen::Vector3d::Zero();  // centre of the head
  Eigen::Vector3d tail = Eigen::Vector3d::Zero();  // tip of the tail
  BirdState state = BirdState::kPerched;
  bool singing = false;  // a song starts at this frame
  // False where the bird is not in the scene at this frame (external trajectories cover
  // only part of the time for some birds); the renderer draws nothing for it.
  bool present = true;
};

// All birds' poses at one frame, indexed by bird id.
using FramePoses = std::vector<BirdPose>;

}  // namespace aviary
