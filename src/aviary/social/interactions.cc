#include <algorithm>
#include <map>
#include <set>

#include <fmt/format.h>

#include "aviary/social/social.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

struct PeriodRef {
  double t0, t1;
  const StationaryPeriod* period;
};

// Stationary periods of each bird, sorted by start, with times in seconds.
std::vector<std::vector<PeriodRef>> PeriodsByBird(const SocialInput& input, std::size_t birds) {
  std::vector<std::vector<PeriodRef>> by_bird(birds);
  for (const auto& p : input.periods) {
    by_bird[p.bird.value()].push_back(
        {p.start.value() / input.fps, p.end.value() / input.fps, &p});
  }
  for (auto& list : by_bird) {
    std::sort(list.begin(), list.end(),
              [](const PeriodRef& a, const PeriodRef& b) { return a.t0 < b.t0; });
  }
  return by_bird;
}

// The period of a bird covering time t (t0 <= t <= t1), if any.
const PeriodRef* Covering(const std::vector<PeriodRef>& list, double t) {
  auto it = std::upper_bound(list.begin(), list.end(), t,
                             [](double v, const PeriodRef& p) { return v < p.t0; });
  if (it == list.begin()) return nullptr;
  --it;
  return t <= it->t1 ? &*it : nullptr;
}

Eigen::Vector3d PositionAt(const PeriodRef& p, double t) {
  const double span = p.t1 - p.t0;
  const double u = span > 0 ? std::clamp((t - p.t0) / span, 0.0, 1.0) : 0.0;
  return p.period->start_position + u * (p.period->end_position - p.period->start_position);
}

std::size_t MaxBirdId(const SocialInput& input) {
  long max_id = -1;
  for (const auto& b : input.birds) max_id = std::max(max_id, b.id.value());
  return static_cast<std::size_t>(max_id + 1);
}

}  // namespace

const char* ToString(InteractionType type) {
  switch (type) {
    case InteractionType::kApproach: return "approach";
    case InteractionType::kLeave: return "leave";
    case InteractionType::kStay: return "stay";
    case InteractionType::kSong: return "song";
  }
  return "?";
}

void ValidateSocialInput(const SocialInput& input) {
  if (!(input.fps > 0)) ThrowInput("social: fps must be > 0 (got {})", input.fps);
  if (input.birds.empty()) ThrowInput("social: no birds");
  std::set<long> ids;
  std::set<std::string> names;
  for (const auto& b : input.birds) {
    if (b.id.value() < 0) ThrowInput("social: bird id {} is negative", b.id.value());
    if (!ids.insert(b.id.value()).second) ThrowInput("social: bird id {} appears twice", b.id.value());
    if (!names.insert(b.name).second) ThrowInput("social: bird name '{}' appears twice", b.name);
  }
  auto known = [&](bird_t id, const std::string& source) {
    if (!ids.count(id.value())) {
      ThrowInput("{}: bird_id {} is not in the list of birds", source, id.value());
    }
  };
  std::map<long, std::vector<const StationaryPeriod*>> by_bird;
  for (const auto& p : input.periods) {
    known(p.bird, p.source);
    if (p.end < p.start) {
      ThrowInput("{}: stationary period of bird {} ends (frame {}) before it starts (frame {})",
                 p.source, p.bird.value(), p.end.value(), p.start.value());
    }
    if (!p.start_position.allFinite() || !p.end_position.allFinite()) {
      ThrowInput("{}: stationary period of bird {} has a non-finite position", p.source,
                 p.bird.value());
    }
    by_bird[p.bird.value()].push_back(&p);
  }
  for (auto& [bird, list] : by_bird) {
    std::sort(list.begin(), list.end(),
              [](const auto* a, const auto* b) { return a->start < b->start; });
    for (std::size_t i = 1; i < list.size(); ++i) {
      // Consecutive periods may share a boundary frame (a motion sequence between them can
      // be a single frame long); they may not overlap beyond it.
      if (list[i]->start < list[i - 1]->end) {
        ThrowInput("{}: stationary period of bird {} (frames {}-{}) overlaps its period at {} "
                   "(frames {}-{})",
                   list[i]->source, bird, list[i]->start.value(), list[i]->end.value(),
                   list[i - 1]->source, list[i - 1]->start.value(), list[i - 1]->end.value());
      }
    }
  }
  for (const auto& s : input.songs) {
    known(s.bird, s.source);
    if (s.frame.value() < 0) ThrowInput("{}: song at negative frame {}", s.source, s.frame.value());
  }
}

InteractionSet DetectInteractions(const SocialInput& input, const SocialOptions& o) {
  ValidateSocialInput(input);
  const std::size_t n = MaxBirdId(input);
  const auto by_bird = PeriodsByBird(input, n);
  std::vector<bool> exists(n, false);
  for (const auto& b : input.birds) exists[b.id.value()] = true;
  InteractionSet set;
  auto add = [&](double time, bird_t actor, bird_t target, InteractionType type) {
    set.events.push_back(
        {time, frame_t(static_cast<long>(std::llround(time * input.fps))), actor, target, type});
  };
  const double d = o.interaction_distance_m;
  const double t_first = input.first_frame / input.fps;
  const double t_last = input.last_frame >= 0 ? input.last_frame / input.fps : 1e300;
  for (std::size_t a = 0; a < n; ++a) {
    for (const PeriodRef& pa : by_bird[a]) {
      for (std::size_t b = 0; b < n; ++b) {
        if (b == a || !exists[b]) continue;
        // a lands beside a perched b: b was there before a landed (b.t0 < t) and still is.
        const PeriodRef* pb = pa.t0 > t_first ? Covering(by_bird[b], pa.t0) : nullptr;
        if (pb && pb->t0 < pa.t0) {
          if ((PositionAt(*pb, pa.t0) - pa.period->start_position).norm() <= d) {
            add(pa.t0, bird_t(static_cast<long>(a)), bird_t(static_cast<long>(b)),
                InteractionType::kApproach);
            const double left_after = pb->t1 - pa.t0;
            if (pb->t1 >= t_last && pa.t0 + o.stay_window_s >= t_last) {
              // b was still there when the recording ended, before the window closed:
              // neither a stay nor a displacement can be told.
            } else if (left_after > o.stay_window_s) {
              add(pa.t0 + o.stay_window_s, bird_t(static_cast<long>(b)),
                  bird_t(static_cast<long>(a)), InteractionType::kStay);
            } else {
              set.displacements.push_back(
                  {pb->t1, bird_t(static_cast<long>(a)), bird_t(static_cast<long>(b))});
            }
          }
        }
        // a takes off from beside a perched b: b was there when a left (b.t0 < t <= b.t1).
        const PeriodRef* pl = pa.t1 < t_last ? Covering(by_bird[b], pa.t1) : nullptr;
        if (const PeriodRef* pb = pl; pb && pb->t0 < pa.t1) {
          if ((PositionAt(*pb, pa.t1) - pa.period->end_position).norm() <= d) {
            add(pa.t1, bird_t(static_cast<long>(a)), bird_t(static_cast<long>(b)),
                InteractionType::kLeave);
          }
        }
      }
    }
  }
  for (const Song& s : input.songs) {
    const double t = s.frame.value() / input.fps;
    const PeriodRef* ps = Covering(by_bird[s.bird.value()], t);
    if (!ps) {
      ++set.songs_unplaced;
      continue;
    }
    const Eigen::Vector3d singer = PositionAt(*ps, t);
    for (std::size_t b = 0; b < n; ++b) {
      if (static_cast<long>(b) == s.bird.value() || !exists[b]) continue;
      if (const PeriodRef* pb = Covering(by_bird[b], t)) {
        if ((PositionAt(*pb, t) - singer).norm() <= d) {
          add(t, s.bird, bird_t(static_cast<long>(b)), InteractionType::kSong);
        }
      }
    }
  }
  std::sort(set.events.begin(), set.events.end(), [](const Interaction& x, const Interaction& y) {
    return std::tie(x.time, x.actor, x.target, x.type) < std::tie(y.time, y.actor, y.target, y.type);
  });
  std::sort(set.displacements.begin(), set.displacements.end(),
            [](const Displacement& x, const Displacement& y) {
              return std::tie(x.time, x.winner, x.loser) < std::tie(y.time, y.winner, y.loser);
            });
  return set;
}

BirdOrder MalesFirst(const std::vector<SocialBird>& birds) {
  BirdOrder order;
  order.birds = birds;
  std::stable_sort(order.birds.begin(), order.birds.end(), [](const auto& a, const auto& b) {
    if (a.sex != b.sex) return a.sex == Sex::kMale;
    return a.id < b.id;
  });
  long max_id = -1;
  for (const auto& b : birds) max_id = std::max(max_id, b.id.value());
  order.index_of.assign(max_id + 1, -1);
  for (std::size_t i = 0; i < order.birds.size(); ++i) {
    order.index_of[order.birds[i].id.value()] = static_cast<int>(i);
  }
  return order;
}

Eigen::MatrixXd CountMatrix(const InteractionSet& set, const BirdOrder& order,
                            InteractionType type, double t0, double t1) {
  const auto n = static_cast<Eigen::Index>(order.birds.size());
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (const auto& e : set.events) {
    if (e.type != type || e.time < t0 || e.time >= t1) continue;
    m(order.index_of[e.actor.value()], order.index_of[e.target.value()]) += 1;
  }
  return m;
}

std::vector<PairBond> FindPairBonds(const SocialInput& input, const InteractionSet& set,
                                    const SocialOptions& o, double t0, double t1) {
  std::map<long, Sex> sex;
  for (const auto& b : input.birds) sex[b.id.value()] = b.sex;
  // received[female][male] = songs she received from him.
  std::map<long, std::map<long, long>> received;
  for (const auto& e : set.events) {
    if (e.type != InteractionType::kSong || e.time < t0 || e.time >= t1) continue;
    if (sex[e.actor.value()] != Sex::kMale || sex[e.target.value()] != Sex::kFemale) continue;
    ++received[e.target.value()][e.actor.value()];
  }
  std::vector<PairBond> bonds;
  for (const auto& [female, from] : received) {
    long total = 0;
    for (const auto& [male, count] : from) total += count;
    for (const auto& [male, count] : from) {
      const double share = static_cast<double>(count) / total;
      if (share > o.bond_threshold && count >= o.min_bond_songs) {
        bonds.push_back({bird_t(female), bird_t(male), share, count, total});
      }
    }
  }
  return bonds;
}

}  // namespace aviary
