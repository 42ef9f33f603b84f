#include "aviary/detect/held_masks.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include <opencv2/core.hpp>

#include "aviary/detect/fusion.h"
#include "aviary/detect/motion_detector.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

// Frames between two takes of a held mask's reference pixels (while they have not changed).
constexpr int kReferenceFrames = 40;

// The centroid of a mask's kept pixels (each block of a subsampled mask at its centre) and
// its area in full-resolution pixels.
cv::Point2d Centroid(const InstanceMask& mask, double* area) {
  double sx = 0, sy = 0, n = 0;
  const double half = 0.5 * (mask.step - 1);
  for (const MaskRun& run : mask.runs) {
    for (int c = run.col_begin; c < run.col_end; c += mask.step) {
      sx += c + half, sy += run.row + half, n += 1;
    }
  }
  *area = n * mask.step * mask.step;
  return n > 0 ? cv::Point2d(sx / n, sy / n) : cv::Point2d(0, 0);
}

}  // namespace

void HeldMaskOptions::Check() const {
  if (still_frames < 0) ThrowInput("--hold-still-frames {}: expected >= 0 (0: off)", still_frames);
  if (!(still_pixels > 0 && still_pixels < 1000)) {
    ThrowInput("--hold-still-pixels {}: expected a distance in (0, 1000) pixels", still_pixels);
  }
  if (!(min_travel >= 0 && min_travel < 1000)) {
    ThrowInput("--hold-min-travel {}: expected mask sizes in [0, 1000)", min_travel);
  }
  if (!(change > 0 && change <= 255)) {
    ThrowInput("--hold-change {}: grey levels in (0, 255]", change);
  }
  if (travel_frames < 1) ThrowInput("--hold-travel-frames {}: expected >= 1", travel_frames);
  if (min_area < 1) ThrowInput("--hold-min-area {}: expected >= 1 pixel", min_area);
  if (!(max_elongation >= 1)) {
    ThrowInput("--hold-max-elongation {}: expected a ratio >= 1", max_elongation);
  }
  if (change_frames < 1) ThrowInput("--hold-change-frames {}: expected >= 1", change_frames);
  if (max_held < 1) ThrowInput("--hold-max {}: expected >= 1 mask per view", max_held);
}

HeldMasks::HeldMasks(const HeldMaskOptions& options) : options_(options) { options.Check(); }

std::vector<InstanceMask> HeldMasks::Update(const std::vector<InstanceMask>& motion,
                                            const cv::Mat& image, frame_t frame) {
  AVIARY_CHECK(image.type() == CV_8UC3);
  if (options_.still_frames == 0) return {};

  // 1. The held masks against this frame: a change that lasts change_frames lets one go.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < held_.size(); ++i) {
    Held& h = held_[i];
    const double change = MeanChangeUnder(h.mask, image, h.reference, h.box.tl());
    h.changed = change > options_.change ? h.changed + 1 : 0;
    if (h.changed >= options_.change_frames) {
      ++dropped_;
      continue;
    }
    if (++h.age >= kReferenceFrames && change < 0.5 * options_.change) {
      image(h.box).copyTo(h.reference);
      h.age = 0;
    }
    if (kept != i) held_[kept] = std::move(h);
    ++kept;
  }
  held_.resize(kept);

  // 2. Follow the motion masks: each joins the nearest last-frame track within its own size
  // (one mask per track, nearest pairs first), or starts a track of its own.
  struct Now {
    const InstanceMask* mask;
    cv::Point2d centroid;
    double area;
  };
  std::vector<Now> now;
  for (const InstanceMask& m : motion) {
    if (m.source != InstanceMask::kMotion) continue;
    double area = 0;
    const cv::Point2d c = Centroid(m, &area);
    if (area > 0) now.push_back({&m, c, area});
  }
  struct Pair {
    double distance;
    std::size_t track, mask;
  };
  std::vector<Pair> pairs;
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    for (std::size_t n = 0; n < now.size(); ++n) {
      const double d = cv::norm(now[n].centroid - tracks_[t].path.back());
      const double reach = 4.0 + std::sqrt(std::max(now[n].area, tracks_[t].area));
      if (d <= reach) pairs.push_back({d, t, n});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    if (a.distance != b.distance) return a.distance < b.distance;
    return a.track != b.track ? a.track < b.track : a.mask < b.mask;
  });
  std::vector<int> track_of(now.size(), -1);
  std::vector<bool> track_taken(tracks_.size(), false);
  for (const Pair& p : pairs) {
    if (track_taken[p.track] || track_of[p.mask] >= 0) continue;
    track_taken[p.track] = true;
    track_of[p.mask] = static_cast<int>(p.track);
  }
  std::vector<Track> next;
  next.reserve(now.size());
  for (std::size_t n = 0; n < now.size(); ++n) {
    Track t;
    if (track_of[n] >= 0) {
      const Track& before = tracks_[track_of[n]];
      t = before;
      const bool put = cv::norm(now[n].centroid - before.path.back()) <= options_.still_pixels &&
                       now[n].area >= 0.75 * before.area && now[n].area <= before.area / 0.75;
      t.still = put ? before.still + 1 : 0;
      // A mask less than half its last area is a piece of a blob that split: where it came
      // from is counted again from here. A departing bird's blob holds the uncovered seat for
      // a few frames; the seat, left behind, must not inherit the blob's travel.
      if (now[n].area < 0.5 * before.area) t.path.clear();
    }
    t.mask = *now[n].mask;
    t.path.push_back(now[n].centroid);
    while (static_cast<int>(t.path.size()) > options_.still_frames + options_.travel_frames + 1) {
      t.path.pop_front();
    }
    t.area = now[n].area;
    // 3. A track that came from elsewhere shortly before it stayed put is a bird that landed:
    // held. The distance is from where the track was travel_frames before it stopped (or
    // began, if later) to where it settled: a landing bird flew in fast, while a departing
    // bird's blob stretches from its seat and leaves the uncovered seat behind as a track of
    // its own that ends where it began, and a blob whose outline wobbles or creeps (a shadow's
    // edge, the background model's start-up) drifts slowly.
    if (!t.held && t.still >= options_.still_frames && t.area >= options_.min_area &&
        cv::norm(t.path.back() - t.path.front()) >= options_.min_travel * std::sqrt(t.area) &&
        MaskElongation(t.mask) <= options_.max_elongation) {
      t.held = true;
      Held h;
      h.mask = t.mask;
      h.mask.source = InstanceMask::kHeld;
      h.mask.score = 1;
      h.box = h.mask.expanded_bbox() & cv::Rect(0, 0, image.cols, image.rows);
      image(h.box).copyTo(h.reference);
      // A new hold replaces the older ones it covers (the same bird settling again).
      held_.erase(std::remove_if(
                      held_.begin(), held_.end(),
                      [&](const Held& old) { return OverlapOverSmaller(old.mask, h.mask) >= 0.5; }),
                  held_.end());
      held_.push_back(std::move(h));
      ++taken_;
      if (static_cast<int>(held_.size()) > options_.max_held) {
        held_.erase(held_.begin());
        ++dropped_;
      }
    }
    next.push_back(std::move(t));
  }
  tracks_ = std::move(next);

  std::vector<InstanceMask> out;
  out.reserve(held_.size());
  for (const Held& h : held_) {
    out.push_back(h.mask);
    out.back().frame = frame;
  }
  return out;
}

void SettleHeldOverlaps(std::vector<InstanceMask>* motion, std::vector<InstanceMask>* held,
                        double min_overlap) {
  std::vector<bool> drop_motion(motion->size(), false), drop_held(held->size(), false);
  for (std::size_t h = 0; h < held->size(); ++h) {
    for (std::size_t m = 0; m < motion->size(); ++m) {
      const InstanceMask& live = (*motion)[m];
      if (live.source != InstanceMask::kMotion || drop_motion[m]) continue;
      if (OverlapOverSmaller((*held)[h], live) < min_overlap) continue;
      if ((*held)[h].expanded_area() > live.expanded_area()) {
        drop_motion[m] = true;
      } else {
        drop_held[h] = true;
        break;
      }
    }
  }
  const auto erase = [](std::vector<InstanceMask>* masks, const std::vector<bool>& drop) {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < masks->size(); ++i) {
      if (drop[i]) continue;
      if (kept != i) (*masks)[kept] = std::move((*masks)[i]);  // (a self-move empties it)
      ++kept;
    }
    masks->resize(kept);
  };
  erase(motion, drop_motion);
  erase(held, drop_held);
}

void AddHeldMasks(std::vector<InstanceMask>* masks, std::vector<InstanceMask> held,
                  double min_overlap, int max_pixels) {
  const std::size_t before = masks->size();
  for (InstanceMask& h : held) {
    bool duplicate = false;
    for (std::size_t i = 0; i < before && !duplicate; ++i) {
      duplicate = OverlapOverSmaller(h, (*masks)[i]) >= min_overlap;
    }
    if (duplicate) continue;
    CapMaskPixels(&h, max_pixels);
    masks->push_back(std::move(h));
  }
}

}  // namespace aviary
