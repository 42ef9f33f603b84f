// Distinct integer id types (camera, frame, track, bird) so that one is never passed where
// another is meant. Each wraps a signed 64-bit value; comparison and hashing are by value.
#pragma once

#include <compare>
#include <cstdint>
#include <functional>
#include <ostream>

#include <fmt/format.h>

namespace aviary {

template <typename Tag>
class StrongId {
 public:
  using value_type = std::int64_t;
  constexpr StrongId() = default;
  constexpr explicit StrongId(value_type value) : value_(value) {}
  constexpr value_type value() const { return value_; }
  constexpr auto operator<=>(const StrongId&) const = default;
  // Pre-increment, for loops over consecutive ids (frames).
  constexpr StrongId& operator++() {
    ++value_;
    return *this;
  }

 private:
  value_type value_ = 0;
};

template <typename Tag>
std::ostream& operator<<(std::ostream& os, StrongId<Tag> id) {
  return os << id.value();
}

struct CameraTag {};
struct FrameTag {};
struct TrackTag {};
struct BirdTag {};

using camera_t = StrongId<CameraTag>;  // index of a camera in its Rig, 0-based
using frame_t = StrongId<FrameTag>;    // frame index at the recording's rate, 0-based
using track_t = StrongId<TrackTag>;
using bird_t = StrongId<BirdTag>;

// Sex of an animal (the social analysis and the WILD files need it; it lives here, at the
// bottom of the module order, so that both can use it).
enum class Sex { kMale, kFemale };
inline const char* ToString(Sex sex) { return sex == Sex::kMale ? "male" : "female"; }

}  // namespace aviary

template <typename Tag>
struct std::hash<aviary::StrongId<Tag>> {
  std::size_t operator()(aviary::StrongId<Tag> id) const noexcept {
    return std::hash<std::int64_t>{}(id.value());
  }
};

template <typename Tag>
struct fmt::formatter<aviary::StrongId<Tag>> : fmt::formatter<std::int64_t> {
  auto format(aviary::StrongId<Tag> id, fmt::format_context& ctx) const {
    return fmt::formatter<std::int64_t>::format(id.value(), ctx);
  }
};
