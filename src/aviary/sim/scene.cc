#include "aviary/sim/scene.h"

#include <algorithm>
#include <random>

#include "aviary/util/error.h"

namespace aviary {

const char* ToString(BirdState state) {
  switch (state) {
    case BirdState::kPerched: return "perched";
    case BirdState::kFlying: return "flying";
    case BirdState::kHopping: return "hopping";
    case BirdState::kFloor: return "floor";
  }
  return "?";
}

AviaryScene MakeReferenceAviary(const AviaryGeometryOptions& o) {
  if (!(o.size.minCoeff() > 0.5)) ThrowInput("aviary size must be at least 0.5 m on every side");
  AviaryScene scene;
  scene.size = o.size;
  const double length = o.size.x(), width = o.size.y(), height = o.size.z();
  // Central perches: two rows (y at 1/3 and 2/3 of the width), evenly spaced along x,
  // each bar along x.
  const int per_row = (o.central_perches + 1) / 2;
  for (int i = 0; i < o.central_perches; ++i) {
    const int row = i / per_row, col = i % per_row;
    const double x = length * (col + 0.5) / per_row;
    const double y = width * (row == 0 ? 1.0 / 3.0 : 2.0 / 3.0);
    const double z = height - o.central_drop;
    Perch p;
    p.kind = PerchKind::kCentral;
    p.bar = {{x - o.central_length / 2, y, z}, {x + o.central_length / 2, y, z}, o.perch_radius};
    scene.perches.push_back(p);
    if (o.poles && col % 2 == 0) {
      // A pole beside every other perch, from floor to ceiling (offset so it does not
      // pierce the bar).
      scene.poles.push_back({{x, y + (row == 0 ? -0.08 : 0.08), 0.0},
                             {x, y + (row == 0 ? -0.08 : 0.08), height},
                             o.pole_radius});
    }
  }
  // Side perches: half on each long wall (y = 0.12 and width - 0.12), evenly spaced.
  const int per_side = (o.side_perches + 1) / 2;
  for (int i = 0; i < o.side_perches; ++i) {
    const int side = i / per_side, col = i % per_side;
    const double x = length * (col + 0.5) / per_side;
    const double y = side == 0 ? 0.12 : width - 0.12;
    const double z = height - o.side_drop;
    Perch p;
    p.kind = PerchKind::kSide;
    p.bar = {{x - o.side_length / 2, y, z}, {x + o.side_length / 2, y, z}, o.perch_radius};
    scene.perches.push_back(p);
  }
  for (int i = 0; i < o.trays; ++i) {
    const double x = length * (i + 1) / (o.trays + 1);
    scene.trays.push_back({{x - 0.2, width / 2 - 0.15, 0.0}, {x + 0.2, width / 2 + 0.15, 0.05}});
  }
  return scene;
}

std::string BirdIdentity::name() const {
  auto cap = [](std::string s) {
    if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
    return s;
  };
  return cap(left_band) + "+" + cap(right_band);
}

std::vector<BirdIdentity> MakeFlock(int birds, int males, std::uint64_t seed) {
  static const char* kColours[] = {"blue", "teal", "green", "pink", "red", "yellow"};
  std::vector<std::pair<int, int>> pairs;
  for (int l = 0; l < 6; ++l)
    for (int r = 0; r < 6; ++r)
      if (l != r) pairs.emplace_back(l, r);
  if (birds < 1 || birds > static_cast<int>(pairs.size())) {
    ThrowInput("--birds {} is outside 1..{} (the number of distinct band pairs)", birds,
               pairs.size());
  }
  if (males < 0 || males > birds) ThrowInput("males {} is outside 0..{}", males, birds);
  std::mt19937_64 rng(seed);
  // Fisher-Yates with our own draws: std::shuffle's algorithm is not specified, and the
  // same seed must give the same flock with every standard library.
  for (std::size_t i = pairs.size() - 1; i > 0; --i) {
    std::swap(pairs[i], pairs[rng() % (i + 1)]);
  }
  std::vector<BirdIdentity> flock;
  for (int i = 0; i < birds; ++i) {
    BirdIdentity b;
    b.id = bird_t(i);
    b.sex = i < males ? Sex::kMale : Sex::kFemale;
    b.left_band = kColours[pairs[i].first];
    b.right_band = kColours[pairs[i].second];
    b.body_length = b.sex == Sex::kMale ? 0.19 : 0.17;
    flock.push_back(b);
  }
  return flock;
}

Occluders SceneOccluders(const AviaryScene& scene) {
  Occluders o;
  for (const Cylinder& pole : scene.poles) o.capsules.push_back({pole.a, pole.b, pole.radius});
  for (const Perch& perch : scene.perches) {
    o.capsules.push_back({perch.bar.a, perch.bar.b, perch.bar.radius});
  }
  for (const AxisBox& tray : scene.trays) o.boxes.push_back({tray.min, tray.max});
  return o;
}

}  // namespace aviary
