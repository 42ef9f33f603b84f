#include "aviary/sim/behaviour.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <queue>

#include <Eigen/Geometry>

#include "aviary/sim/random.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

// Where a stationary bird is: its body centre, the horizontal direction it faces, and what
// it stands on.
struct Spot {
  Vector3d centre = Vector3d::Zero();
  Vector3d forward = Vector3d::UnitX();
  BirdState state = BirdState::kPerched;  // kPerched (perch or wall) or kFloor
  int perch = -1;                         // index in scene.perches, -1 for floor and wall
};

// A small move inside a stationary period: from `start` the bird moves (hops along its
// perch, or turns) to `spot` over `duration` seconds.
struct SmallMove {
  double start = 0;
  double duration = 0.25;
  Spot spot;
};

struct Segment {
  enum Kind { kStationary, kFlight, kPause } kind = kStationary;
  double t0 = 0, t1 = 0;
  Spot spot;                      // stationary and pause: where; flight: the destination
  Spot from;                      // flight: the origin
  double arc = 0;                 // flight: upward bulge of the path (m)
  Vector3d lateral = Vector3d::Zero();  // flight: sideways bulge
  std::vector<SmallMove> moves;   // stationary only, in time order
  bool trip_start = false;        // first flight leg of a trip
};

struct BirdTimeline {
  std::vector<Segment> segments;
  double next_take_off = 0;
  int version = 0;  // invalidates queued take-off events when rescheduled
  Spot reserved;    // where the bird is, or will land when in flight
  bool flying = false;
};

struct Event {
  double time;
  int bird;
  enum Kind { kTakeOff, kLand } kind;
  int version;
  bool operator>(const Event& o) const {
    if (time != o.time) return time > o.time;
    if (bird != o.bird) return bird > o.bird;
    return kind > o.kind;
  }
};

double Smoothstep(double s) { return 0.5 - 0.5 * std::cos(kPi * std::clamp(s, 0.0, 1.0)); }

Vector3d Horizontal(const Vector3d& v) {
  Vector3d h(v.x(), v.y(), 0);
  const double n = h.norm();
  return n > 1e-9 ? Vector3d(h / n) : Vector3d::UnitX();
}

Vector3d RotateYaw(const Vector3d& v, double angle) {
  return Eigen::AngleAxisd(angle, Vector3d::UnitZ()) * v;
}

class Simulator {
 public:
  Simulator(const AviaryScene& scene, const std::vector<BirdIdentity>& flock,
            const BehaviourOptions& o, std::uint64_t seed)
      : scene_(scene), flock_(flock), o_(o), rng_(seed), birds_(flock.size()) {
    MakeSocialStructure();
  }

  BehaviourTruth Run(long frames, double fps) {
    const double t_start = -o_.warm_up_s;
    const double t_end = static_cast<double>(frames) / fps;
    for (std::size_t b = 0; b < birds_.size(); ++b) {
      Spot spot = RandomFreeSpot(static_cast<int>(b));
      birds_[b].reserved = spot;
      Segment s;
      s.kind = Segment::kStationary;
      s.t0 = t_start;
      s.spot = spot;
      birds_[b].segments.push_back(s);
      ScheduleTakeOff(static_cast<int>(b), t_start + Uniform(0, 1) * StationaryDuration());
    }
    while (!queue_.empty()) {
      const Event e = queue_.top();
      queue_.pop();
      if (e.time > t_end) break;
      if (e.kind == Event::kTakeOff) {
        if (e.version != birds_[e.bird].version) continue;
        TakeOff(e.bird, e.time);
      } else {
        Land(e.bird, e.time);
      }
    }
    // Close every bird's last segment at the end of the session.
    for (auto& bird : birds_) {
      Segment& last = bird.segments.back();
      if (last.kind == Segment::kStationary) last.t1 = std::max(last.t1, t_end + 1.0);
    }
    BehaviourTruth truth;
    truth.social = social_;
    SamplePoses(frames, fps, truth);
    MakePeriods(frames, fps, truth);
    return truth;
  }

 private:
  double Uniform(double lo, double hi) { return rng_.Uniform(lo, hi); }

  // Two-piece log-normal: exact median and 10th/90th percentiles. The quantile is drawn
  // stratified: every block of kStrata draws takes one from each 1/kStrata slice of the
  // distribution, in random order, so that even a 15-minute session (about 250 periods)
  // reproduces the percentiles closely instead of scattering by +-20% as iid draws would.
  double StationaryDuration() {
    constexpr int kStrata = 20;
    if (strata_.empty()) {
      for (int i = 0; i < kStrata; ++i) strata_.push_back(i);
      for (std::size_t i = strata_.size(); i > 1; --i) {
        std::swap(strata_[i - 1], strata_[rng_.Index(i)]);
      }
    }
    const int stratum = strata_.back();
    strata_.pop_back();
    const double z = SimRandom::InverseNormalCdf((stratum + rng_.Uniform()) / kStrata);
    const double z90 = 1.2815515655446004;
    const double sigma = z < 0 ? std::log(o_.stationary_median_s / o_.stationary_p10_s) / z90
                               : std::log(o_.stationary_p90_s / o_.stationary_median_s) / z90;
    const double d = o_.stationary_median_s * std::exp(sigma * z);
    return std::clamp(d, o_.stationary_min_s, o_.stationary_max_s);
  }

  void MakeSocialStructure() {
    std::vector<int> males, females;
    for (const auto& b : flock_) {
      (b.sex == Sex::kMale ? males : females).push_back(static_cast<int>(b.id.value()));
    }
    // Dominance: a random order of the males.
    std::vector<int> order = males;
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng_.Index(i)]);
    rank_.assign(flock_.size(), -1);
    for (std::size_t r = 0; r < order.size(); ++r) {
      rank_[order[r]] = static_cast<int>(r);
      social_.dominance.push_back(bird_t(order[r]));
    }
    // Pair bonds: two thirds of the females (the paper: 6 of 9), the most dominant male
    // taking two, then one each down the order.
    std::vector<int> shuffled = females;
    for (std::size_t i = shuffled.size(); i > 1; --i) {
      std::swap(shuffled[i - 1], shuffled[rng_.Index(i)]);
    }
    const std::size_t bonds = males.empty() ? 0 : (2 * females.size() + 2) / 3;
    partner_.assign(flock_.size(), {});
    for (std::size_t i = 0; i < bonds && i < shuffled.size(); ++i) {
      const std::size_t slot = i == 0 ? 0 : i - 1;
      const int male = order[slot % order.size()];
      const int female = shuffled[i];
      social_.pair_bonds.emplace_back(bird_t(female), bird_t(male));
      partner_[female].push_back(male);
      partner_[male].push_back(female);
    }
  }

  bool IsMale(int b) const { return flock_[b].sex == Sex::kMale; }
  bool Bonded(int a, int b) const {
    return std::find(partner_[a].begin(), partner_[a].end(), b) != partner_[a].end();
  }

  Spot PerchSpot(int perch, double along) const {
    const Cylinder& bar = scene_.perches[perch].bar;
    Spot s;
    s.perch = perch;
    s.state = BirdState::kPerched;
    s.centre = bar.a + along * (bar.b - bar.a) + Vector3d(0, 0, bar.radius + 0.045);
    // Birds face across the bar.
    const Vector3d axis = Horizontal(bar.b - bar.a);
    s.forward = Vector3d(-axis.y(), axis.x(), 0);
    return s;
  }

  // Faces a perched bird one way or the other across its bar; by the wall, into the aviary.
  void OrientOnPerch(Spot& s) {
    if (scene_.perches[s.perch].kind == PerchKind::kSide) {
      const Vector3d inward = Horizontal(scene_.size / 2 - s.centre);
      if (s.forward.dot(inward) < 0) s.forward = -s.forward;
    } else if (rng_.Bernoulli(0.5)) {
      s.forward = -s.forward;
    }
  }

  Spot RandomSpot(double floor_weight, double wall_weight) {
    const double u = rng_.Uniform();
    const Vector3d& size = scene_.size;
    Spot s;
    if (u < floor_weight || scene_.perches.empty()) {
      s.state = BirdState::kFloor;
      s.centre = {Uniform(0.25, size.x() - 0.25), Uniform(0.25, size.y() - 0.25), 0.045};
      s.forward = RotateYaw(Vector3d::UnitX(), Uniform(-kPi, kPi));
      return s;
    }
    if (u < floor_weight + wall_weight) {
      // Clinging to the wall mesh of a long side.
      const bool far_side = rng_.Bernoulli(0.5);
      s.state = BirdState::kPerched;
      s.centre = {Uniform(0.3, size.x() - 0.3), far_side ? size.y() - 0.06 : 0.06,
                  Uniform(0.6, size.z() - 0.3)};
      s.forward = Vector3d(rng_.Bernoulli(0.5) ? 1 : -1, 0, 0);
      return s;
    }
    const int perch = static_cast<int>(rng_.Index(scene_.perches.size()));
    s = PerchSpot(perch, Uniform(0.06, 0.94));
    OrientOnPerch(s);
    s.forward = RotateYaw(s.forward, Uniform(-0.4, 0.4));
    return s;
  }

  bool Free(const Spot& spot, int self) const {
    for (std::size_t b = 0; b < birds_.size(); ++b) {
      if (static_cast<int>(b) == self) continue;
      if ((birds_[b].reserved.centre - spot.centre).norm() < o_.min_spacing_m) return false;
    }
    return true;
  }

  Spot RandomFreeSpot(int self) {
    for (int attempt = 0; attempt < 200; ++attempt) {
      Spot s = RandomSpot(o_.floor_weight, o_.wall_weight);
      if (Free(s, self)) return s;
    }
    return RandomSpot(o_.floor_weight, o_.wall_weight);
  }

  // A spot within the interaction distance of `target`'s spot (same perch where it has one).
  // Birds other than `self` and `partner` within the interaction distance of `spot`.
  int Crowd(const Spot& spot, int self, int partner) const {
    int n = 0;
    for (std::size_t b = 0; b < birds_.size(); ++b) {
      const int other = static_cast<int>(b);
      if (other == self || other == partner) continue;
      n += (birds_[b].reserved.centre - spot.centre).norm() <= o_.interaction_distance_m;
    }
    return n;
  }

  // A spot beside `target`'s, preferring one with no third bird in reach (a bird joining its
  // partner sits on the side away from the others).
  std::optional<Spot> SpotNear(const Spot& target, int self, int target_bird) {
    std::optional<Spot> best;
    int best_crowd = 1 << 30;
    for (int attempt = 0; attempt < 12; ++attempt) {
      auto s = OneSpotNear(target, self);
      if (!s) continue;
      const int crowd = Crowd(*s, self, target_bird);
      if (crowd < best_crowd) {
        best = s;
        best_crowd = crowd;
      }
      if (crowd == 0) break;
    }
    return best;
  }

  std::optional<Spot> OneSpotNear(const Spot& target, int self) {
    for (int attempt = 0; attempt < 20; ++attempt) {
      Spot s;
      if (target.perch >= 0) {
        const Cylinder& bar = scene_.perches[target.perch].bar;
        const double length = (bar.b - bar.a).norm();
        const double along0 = (target.centre - bar.a).dot(bar.b - bar.a) / (length * length);
        const double offset =
            Uniform(o_.min_spacing_m + 0.02, o_.interaction_distance_m * 0.9) / length;
        const double along = along0 + (rng_.Bernoulli(0.5) ? offset : -offset);
        if (along < 0.03 || along > 0.97) continue;
        s = PerchSpot(target.perch, along);
        OrientOnPerch(s);
      } else {
        s = target;
        s.perch = -1;
        const double angle = Uniform(-kPi, kPi);
        const double r = Uniform(o_.min_spacing_m + 0.02, o_.interaction_distance_m * 0.9);
        s.centre += r * Vector3d(std::cos(angle), std::sin(angle), 0);
        if (target.state == BirdState::kPerched) continue;  // the wall: no room beside
        const Vector3d& size = scene_.size;
        if (s.centre.x() < 0.2 || s.centre.x() > size.x() - 0.2 || s.centre.y() < 0.2 ||
            s.centre.y() > size.y() - 0.2) {
          continue;
        }
      }
      if (Free(s, self)) return s;
    }
    return std::nullopt;
  }

  // The final destination of a trip, chosen with the social structure in mind.
  Spot ChooseDestination(int b, const Spot& from) {
    // Males approach other males, the dominant ones more often.
    if (IsMale(b) && !social_.dominance.empty()) {
      const double n = static_cast<double>(social_.dominance.size());
      const double p = o_.male_approach_probability * (1.5 - rank_[b] / std::max(1.0, n - 1));
      if (rng_.Bernoulli(p)) {
        // Mostly a subordinate male (the paper's dominant male "frequently approaches" the
        // males that then leave), sometimes any other male.
        std::vector<int> others, below;
        for (const auto& m : social_.dominance) {
          const int id = static_cast<int>(m.value());
          if (id == b || birds_[id].flying) continue;
          others.push_back(id);
          if (rank_[id] > rank_[b]) below.push_back(id);
        }
        if (!below.empty() && rng_.Bernoulli(0.8)) others = below;
        if (!others.empty()) {
          const int target = others[rng_.Index(others.size())];
          if (auto s = SpotNear(birds_[target].reserved, b, target)) return *s;
        }
      }
    }
    // Otherwise: candidates weighted by distance and by closeness to a bonded partner.
    constexpr int kCandidates = 40;
    std::vector<Spot> candidates;
    std::vector<double> weights;
    double total = 0;
    for (int i = 0; i < kCandidates; ++i) {
      Spot s = RandomSpot(o_.floor_weight, o_.wall_weight);
      const double d = (s.centre - from.centre).norm();
      if (d < 0.3 || !Free(s, b)) continue;
      double w = std::exp(-d / o_.distance_scale_m);
      for (int partner : partner_[b]) {
        if ((birds_[partner].reserved.centre - s.centre).norm() < o_.interaction_distance_m) {
          w *= o_.bond_attraction;
        }
      }
      if (!IsMale(b)) {
        // A female keeps away from males other than her partner.
        for (const auto& m : social_.dominance) {
          const int male = static_cast<int>(m.value());
          if (Bonded(b, male)) continue;
          if ((birds_[male].reserved.centre - s.centre).norm() < o_.interaction_distance_m) {
            w *= 0.2;
          }
        }
      }
      candidates.push_back(s);
      weights.push_back(w);
      total += w;
    }
    // A bonded bird also seeks its partner directly now and then.
    for (int partner : partner_[b]) {
      if (birds_[partner].flying || !rng_.Bernoulli(o_.partner_seek_probability)) continue;
      if (auto s = SpotNear(birds_[partner].reserved, b, partner)) return *s;
    }
    if (candidates.empty()) return RandomFreeSpot(b);
    double u = rng_.Uniform() * total;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      u -= weights[i];
      if (u <= 0) return candidates[i];
    }
    return candidates.back();
  }

  // A pause spot for an intermediate leg: the wall mesh, the floor or a perch, nearby.
  Spot ChoosePauseSpot(int b, const Spot& from) {
    Spot best = RandomSpot(0.3, 0.5);
    double best_score = -1;
    for (int i = 0; i < 8; ++i) {
      Spot s = RandomSpot(0.3, 0.5);
      const double d = (s.centre - from.centre).norm();
      if (d < 0.3 || !Free(s, b)) continue;
      const double score = std::exp(-d / o_.distance_scale_m) * rng_.Uniform();
      if (score > best_score) {
        best = s;
        best_score = score;
      }
    }
    return best;
  }

  Segment Flight(const Spot& from, const Spot& to, double t0) {
    Segment f;
    f.kind = Segment::kFlight;
    f.from = from;
    f.spot = to;
    f.t0 = t0;
    const double d = (to.centre - from.centre).norm();
    f.t1 = t0 + o_.take_off_landing_s + d / Uniform(o_.speed_min_mps, o_.speed_max_mps);
    f.arc = o_.arc_height_m * Uniform(0.2, 1.0) * std::min(1.0, d / 1.5);
    const Vector3d dir = Horizontal(to.centre - from.centre);
    f.lateral = Vector3d(-dir.y(), dir.x(), 0) * Uniform(-0.15, 0.15) * std::min(1.0, d / 2.0);
    return f;
  }

  void ScheduleTakeOff(int b, double time) {
    BirdTimeline& bird = birds_[b];
    bird.next_take_off = time;
    ++bird.version;
    bird.segments.back().t1 = time;
    queue_.push({time, b, Event::kTakeOff, bird.version});
  }

  void TakeOff(int b, double t) {
    BirdTimeline& bird = birds_[b];
    Segment& stay = bird.segments.back();
    stay.t1 = t;
    // Small moves planned after the take-off never happen.
    while (!stay.moves.empty() && stay.moves.back().start + stay.moves.back().duration > t) {
      stay.moves.pop_back();
    }
    Spot from = stay.moves.empty() ? stay.spot : stay.moves.back().spot;
    int legs = 1;
    while (rng_.Bernoulli(o_.extra_leg_probability) && legs < 6) ++legs;
    double time = t;
    bird.flying = true;
    for (int leg = 0; leg < legs; ++leg) {
      const bool last = leg == legs - 1;
      const Spot to = last ? ChooseDestination(b, from) : ChoosePauseSpot(b, from);
      Segment f = Flight(from, to, time);
      f.trip_start = leg == 0;
      bird.segments.push_back(f);
      time = f.t1;
      if (!last) {
        Segment pause;
        pause.kind = Segment::kPause;
        pause.spot = to;
        pause.t0 = time;
        pause.t1 = time + Uniform(o_.pause_min_s, o_.pause_max_s);
        bird.segments.push_back(pause);
        time = pause.t1;
      }
      from = to;
      if (last) bird.reserved = to;
    }
    queue_.push({time, b, Event::kLand, 0});
  }

  void Land(int b, double t) {
    BirdTimeline& bird = birds_[b];
    bird.flying = false;
    Segment stay;
    stay.kind = Segment::kStationary;
    stay.t0 = t;
    stay.spot = bird.reserved;
    bird.segments.push_back(stay);
    const double duration = StationaryDuration();
    PlanSmallMoves(bird.segments.back(), t, t + duration);
    ScheduleTakeOff(b, t + duration);
    // Displacements: a lower-ranked male leaves a male landing beside him; a female often
    // leaves a male that is not her partner.
    for (std::size_t c = 0; c < birds_.size(); ++c) {
      const int other = static_cast<int>(c);
      if (other == b || birds_[c].flying) continue;
      if ((birds_[c].reserved.centre - stay.spot.centre).norm() > o_.interaction_distance_m) {
        continue;
      }
      double p = 0;
      if (IsMale(b) && IsMale(other) && rank_[b] < rank_[other]) p = o_.displacement_probability;
      if (IsMale(b) && !IsMale(other) && !Bonded(b, other)) p = o_.female_leave_probability;
      if (p > 0 && rng_.Bernoulli(p)) {
        const double leave = t + Uniform(0.15, o_.leave_window_s * 0.9);
        if (leave < birds_[c].next_take_off) ScheduleTakeOff(other, leave);
      }
    }
  }

  void PlanSmallMoves(Segment& stay, double t0, double t1) {
    Spot current = stay.spot;
    double t = t0 + rng_.Exponential(o_.small_move_rate);
    while (t < t1 - 1.0) {
      SmallMove move;
      move.start = t;
      move.spot = current;
      if (current.perch >= 0 && rng_.Bernoulli(0.5)) {
        // A hop along the perch.
        const Cylinder& bar = scene_.perches[current.perch].bar;
        const Vector3d axis = (bar.b - bar.a).normalized();
        const double step = Uniform(0.03, o_.small_move_max_m) * (rng_.Bernoulli(0.5) ? 1 : -1);
        const double along = (current.centre - bar.a).dot(axis) + step;
        if (along > 0.04 && along < (bar.b - bar.a).norm() - 0.04) {
          move.spot.centre += step * axis;
          move.duration = 0.25;
        }
      } else {
        // A turn on the spot.
        move.spot.forward = RotateYaw(current.forward, Uniform(-0.9, 0.9));
        move.duration = 0.2;
      }
      stay.moves.push_back(move);
      current = move.spot;
      t += move.duration + rng_.Exponential(o_.small_move_rate);
    }
  }

  // Head and tail from a body centre and the direction the bird faces; the bird is shifted
  // where needed so that neither leaves the aviary (a steep take-off from the floor would
  // put the tail through it).
  void HeadTail(const Vector3d& centre, const Vector3d& forward, double length, bool perched,
                BirdPose* pose) const {
    const Vector3d up = Vector3d::UnitZ();
    pose->head = centre + forward * 0.38 * length + up * (perched ? 0.2 : 0.05) * length;
    pose->tail = centre - forward * 0.55 * length - up * (perched ? 0.15 : 0.0) * length;
    for (int axis = 0; axis < 3; ++axis) {
      const double lo = std::min(pose->head[axis], pose->tail[axis]);
      const double hi = std::max(pose->head[axis], pose->tail[axis]);
      double shift = 0;
      if (lo < 0.01) shift = 0.01 - lo;
      if (hi > scene_.size[axis] - 0.01) shift = scene_.size[axis] - 0.01 - hi;
      pose->head[axis] += shift;
      pose->tail[axis] += shift;
    }
  }

  BirdPose PoseAt(const Segment& s, double t, double length) const {
    BirdPose pose;
    if (s.kind == Segment::kFlight) {
      const double span = std::max(1e-6, s.t1 - s.t0);
      const double u = std::clamp((t - s.t0) / span, 0.0, 1.0);
      auto centre_at = [&](double v) {
        const double bulge = std::sin(kPi * v);
        Vector3d c = s.from.centre + (s.spot.centre - s.from.centre) * Smoothstep(v) +
                     Vector3d::UnitZ() * s.arc * bulge + s.lateral * bulge;
        c.z() = std::clamp(c.z(), 0.04, scene_.size.z() - 0.06);
        c.x() = std::clamp(c.x(), 0.05, scene_.size.x() - 0.05);
        c.y() = std::clamp(c.y(), 0.05, scene_.size.y() - 0.05);
        return c;
      };
      const Vector3d c = centre_at(u);
      Vector3d velocity = centre_at(std::min(1.0, u + 0.01)) - centre_at(std::max(0.0, u - 0.01));
      Vector3d forward = velocity.norm() > 1e-6 ? Vector3d(velocity.normalized()) : s.from.forward;
      // Near take-off and landing the bird turns from its perched heading.
      const double blend = std::min(1.0, std::min(u, 1 - u) * 8);
      const Vector3d perched = u < 0.5 ? s.from.forward : s.spot.forward;
      forward = (blend * forward + (1 - blend) * perched).normalized();
      HeadTail(c, forward, length, false, &pose);
      pose.state = BirdState::kFlying;
      return pose;
    }
    Spot spot = s.spot;
    pose.state = spot.state;
    for (const SmallMove& m : s.moves) {
      if (t < m.start) break;
      if (t < m.start + m.duration) {
        const double v = Smoothstep((t - m.start) / m.duration);
        Spot mid = spot;
        mid.centre = spot.centre + v * (m.spot.centre - spot.centre);
        mid.forward = (spot.forward + v * (m.spot.forward - spot.forward)).normalized();
        HeadTail(mid.centre, mid.forward, length, true, &pose);
        pose.state = BirdState::kHopping;
        return pose;
      }
      spot = m.spot;
    }
    HeadTail(spot.centre, spot.forward, length, true, &pose);
    return pose;
  }

  void SamplePoses(long frames, double fps, BehaviourTruth& truth) {
    truth.poses.assign(frames, FramePoses(birds_.size()));
    std::vector<std::size_t> cursor(birds_.size(), 0);
    std::vector<double> last_song(birds_.size(), -1e9);
    for (long f = 0; f < frames; ++f) {
      const double t = f / fps;
      for (std::size_t b = 0; b < birds_.size(); ++b) {
        const auto& segments = birds_[b].segments;
        while (cursor[b] + 1 < segments.size() && segments[cursor[b]].t1 <= t) ++cursor[b];
        truth.poses[f][b] = PoseAt(segments[cursor[b]], t, flock_[b].body_length);
      }
      // Songs: males sing while stationary, most near their bonded female.
      for (std::size_t b = 0; b < birds_.size(); ++b) {
        const int bird = static_cast<int>(b);
        BirdPose& pose = truth.poses[f][b];
        if (!IsMale(bird) || pose.state == BirdState::kFlying || t - last_song[b] < 2.0) continue;
        if (birds_[b].segments[cursor[b]].kind != Segment::kStationary) continue;
        // A male courts his bonded female(s) in private: beside her he sings at the bonded
        // rate unless a female not bonded to him is in earshot too, then at the other-female
        // rate.
        bool bonded_near = false, other_near = false;
        for (std::size_t c = 0; c < birds_.size(); ++c) {
          const int other = static_cast<int>(c);
          if (IsMale(other) || truth.poses[f][c].state == BirdState::kFlying) continue;
          if ((truth.poses[f][c].head - pose.head).norm() > o_.interaction_distance_m) continue;
          (Bonded(bird, other) ? bonded_near : other_near) = true;
        }
        const double rate = bonded_near && !other_near ? o_.song_rate_near_bonded
                            : bonded_near || other_near ? o_.song_rate_near_female
                                                        : o_.song_rate_alone;
        if (rng_.Bernoulli(rate / fps)) {
          pose.singing = true;
          last_song[b] = t;
        }
      }
    }
  }

  // Frames of the periods. A stationary period covers the frames at which the bird is
  // really stationary (from the first frame after landing to the last before take-off); the
  // trip between two shares their boundary frames (the paper: the end point of a stationary
  // sequence is the start point of the following motion sequence).
  void MakePeriods(long frames, double fps, BehaviourTruth& truth) const {
    auto after = [&](double t) { return static_cast<long>(std::ceil(t * fps - 1e-9)); };
    auto before = [&](double t) { return static_cast<long>(std::floor(t * fps + 1e-9)); };
    for (std::size_t b = 0; b < birds_.size(); ++b) {
      const auto& segments = birds_[b].segments;
      for (std::size_t i = 0; i < segments.size(); ++i) {
        const Segment& s = segments[i];
        TruePeriod p;
        p.bird = bird_t(static_cast<long>(b));
        long f0 = 0, f1 = 0;
        if (s.kind == Segment::kStationary) {
          p.stationary = true;
          f0 = after(s.t0);
          f1 = std::max(f0, before(s.t1));
        } else if (s.kind == Segment::kFlight && s.trip_start) {
          // A trip: from this take-off to the landing that ends its last leg.
          p.stationary = false;
          std::size_t j = i;
          while (j + 1 < segments.size() && segments[j + 1].kind != Segment::kStationary) ++j;
          const bool landed = j + 1 < segments.size();
          f0 = before(s.t0);
          const long land = landed ? std::max(after(segments[j].t1), before(s.t0) + 1) : frames;
          f1 = land;
        } else {
          continue;
        }
        if (f1 < 0 || f0 > frames - 1) continue;
        p.truncated = f0 < 0 || f1 > frames - 1;
        p.start = frame_t(std::max<long>(f0, 0));
        p.end = frame_t(std::min<long>(f1, frames - 1));
        truth.periods.push_back(p);
      }
    }
  }

  const AviaryScene& scene_;
  const std::vector<BirdIdentity>& flock_;
  const BehaviourOptions& o_;
  SimRandom rng_;
  std::vector<BirdTimeline> birds_;
  std::vector<int> strata_;                // stratified quantile draws left in the block
  std::vector<int> rank_;                   // dominance rank of each male (0 = top), -1 female
  std::vector<std::vector<int>> partner_;   // bonded partners of each bird
  SocialTruth social_;
  std::priority_queue<Event, std::vector<Event>, std::greater<Event>> queue_;
};

}  // namespace

void ValidateBehaviourOptions(const BehaviourOptions& o) {
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) ThrowInput("behaviour.{} must be > 0 (got {})", name, v);
  };
  auto probability = [](double v, const char* name) {
    if (!(v >= 0 && v <= 1)) ThrowInput("behaviour.{} must be in [0, 1] (got {})", name, v);
  };
  positive(o.stationary_median_s, "stationary_median_s");
  positive(o.stationary_p10_s, "stationary_p10_s");
  positive(o.stationary_p90_s, "stationary_p90_s");
  if (!(o.stationary_p10_s < o.stationary_median_s && o.stationary_median_s < o.stationary_p90_s)) {
    ThrowInput("behaviour: need stationary_p10_s < stationary_median_s < stationary_p90_s");
  }
  positive(o.stationary_min_s, "stationary_min_s");
  if (!(o.stationary_max_s > o.stationary_min_s)) {
    ThrowInput("behaviour.stationary_max_s must exceed stationary_min_s");
  }
  if (!(o.extra_leg_probability >= 0 && o.extra_leg_probability < 1)) {
    ThrowInput("behaviour.extra_leg_probability must be in [0, 1)");
  }
  positive(o.pause_min_s, "pause_min_s");
  if (!(o.pause_max_s >= o.pause_min_s)) ThrowInput("behaviour.pause_max_s < pause_min_s");
  positive(o.take_off_landing_s, "take_off_landing_s");
  positive(o.speed_min_mps, "speed_min_mps");
  if (!(o.speed_max_mps >= o.speed_min_mps)) ThrowInput("behaviour.speed_max_mps < speed_min_mps");
  if (!(o.arc_height_m >= 0)) ThrowInput("behaviour.arc_height_m must be >= 0");
  positive(o.distance_scale_m, "distance_scale_m");
  probability(o.floor_weight, "floor_weight");
  probability(o.wall_weight, "wall_weight");
  if (o.floor_weight + o.wall_weight > 1) ThrowInput("behaviour: floor_weight + wall_weight > 1");
  positive(o.min_spacing_m, "min_spacing_m");
  if (!(o.bond_attraction >= 0)) ThrowInput("behaviour.bond_attraction must be >= 0");
  probability(o.male_approach_probability, "male_approach_probability");
  probability(o.partner_seek_probability, "partner_seek_probability");
  probability(o.displacement_probability, "displacement_probability");
  probability(o.female_leave_probability, "female_leave_probability");
  positive(o.interaction_distance_m, "interaction_distance_m");
  positive(o.leave_window_s, "leave_window_s");
  for (double rate : {o.song_rate_near_bonded, o.song_rate_near_female, o.song_rate_alone,
                      o.small_move_rate}) {
    if (!(rate >= 0) || !std::isfinite(rate)) ThrowInput("behaviour: rates must be >= 0");
  }
  if (!(o.small_move_rate > 0)) ThrowInput("behaviour.small_move_rate must be > 0");
  if (!(o.small_move_max_m > 0.03 && o.small_move_max_m < 0.1)) {
    ThrowInput("behaviour.small_move_max_m must be in (0.03, 0.1): small moves stay under the "
               "annotators' 10 cm");
  }
  if (!(o.warm_up_s >= 0)) ThrowInput("behaviour.warm_up_s must be >= 0");
}

BehaviourTruth SimulateBehaviour(const AviaryScene& scene, const std::vector<BirdIdentity>& flock,
                                 const BehaviourOptions& options, long frames, double fps,
                                 std::uint64_t seed) {
  ValidateBehaviourOptions(options);
  if (frames <= 0) ThrowInput("the session must have at least one frame");
  if (!(fps > 0)) ThrowInput("fps must be > 0");
  Simulator sim(scene, flock, options, seed);
  return sim.Run(frames, fps);
}

}  // namespace aviary
