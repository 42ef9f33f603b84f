#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "aviary/social/social.h"
#include "aviary/util/error.h"

namespace aviary {
namespace {

// State index of an interaction within a male-female pair: type (approach, leave, song,
// stay) times who acts (male 0, female 1).
int PairState(InteractionType type, bool male_acts) {
  const int t = type == InteractionType::kApproach ? 0
                : type == InteractionType::kLeave  ? 1
                : type == InteractionType::kSong   ? 2
                                                   : 3;
  return 2 * t + (male_acts ? 0 : 1);
}

}  // namespace

const std::vector<std::string> kEthogramStates = {
    "male_approaches", "female_approaches", "male_leaves", "female_leaves",
    "male_sings",      "female_sings",      "male_stays",  "female_stays"};

Eigen::MatrixXd Ethogram::probability() const {
  Eigen::MatrixXd p = counts;
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    if (n(i) > 0) p.row(i) /= n(i);
  }
  return p;
}

Ethograms TransitionEthograms(const SocialInput& input, const InteractionSet& set,
                              const std::vector<PairBond>& bonds, const SocialOptions& o,
                              double t0, double t1) {
  std::map<long, Sex> sex;
  for (const auto& b : input.birds) sex[b.id.value()] = b.sex;
  // The interactions of each male-female pair, in time order.
  std::map<std::pair<long, long>, std::vector<const Interaction*>> by_pair;  // (male, female)
  for (const auto& e : set.events) {
    if (e.time < t0 || e.time >= t1) continue;
    const long a = e.actor.value(), b = e.target.value();
    if (sex[a] == sex[b]) continue;
    const long male = sex[a] == Sex::kMale ? a : b;
    const long female = male == a ? b : a;
    by_pair[{male, female}].push_back(&e);
  }
  const int k = static_cast<int>(kEthogramStates.size());
  Ethograms out;
  for (Ethogram* e : {&out.bonded, &out.nonbonded}) {
    e->counts = Eigen::MatrixXd::Zero(k, k);
    e->n = Eigen::VectorXd::Zero(k);
  }
  for (const auto& [pair, events] : by_pair) {
    const bool bonded = std::any_of(bonds.begin(), bonds.end(), [&](const PairBond& b) {
      return b.male.value() == pair.first && b.female.value() == pair.second;
    });
    Ethogram& e = bonded ? out.bonded : out.nonbonded;
    for (std::size_t i = 1; i < events.size(); ++i) {
      const Interaction& prev = *events[i - 1];
      const Interaction& next = *events[i];
      if (next.time - prev.time > o.transition_max_gap_s) continue;
      const int from = PairState(prev.type, prev.actor.value() == pair.first);
      const int to = PairState(next.type, next.actor.value() == pair.first);
      e.counts(from, to) += 1;
      e.n(from) += 1;
    }
  }
  return out;
}

Eigen::VectorXd DavidsScores(const Eigen::MatrixXd& wins) {
  const Eigen::Index n = wins.rows();
  // P(i beats j) = wins_ij / (wins_ij + wins_ji), 0 where they never met (David 1987).
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      const double met = wins(i, j) + wins(j, i);
      if (i != j && met > 0) p(i, j) = wins(i, j) / met;
    }
  }
  const Eigen::VectorXd w = p.rowwise().sum();
  const Eigen::VectorXd l = p.colwise().sum().transpose();
  const Eigen::VectorXd w2 = p * w;
  const Eigen::VectorXd l2 = p.transpose() * l;
  return w + w2 - l - l2;
}

std::vector<DominanceRow> Dominance(const SocialInput& input, const InteractionSet& set,
                                    const SocialOptions& o, double t0, double t1) {
  const BirdOrder order = MalesFirst(input.birds);
  const auto n = static_cast<Eigen::Index>(order.birds.size());
  Eigen::MatrixXd wins = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd elo = Eigen::VectorXd::Constant(n, o.elo_start);
  for (const auto& d : set.displacements) {
    if (d.time < t0 || d.time >= t1) continue;
    const int w = order.index_of[d.winner.value()], l = order.index_of[d.loser.value()];
    // A female leaving a male who lands beside her is courtship, not rank (it shows in the
    // leave matrix): dominance is scored within each sex.
    if (order.birds[w].sex != order.birds[l].sex) continue;
    wins(w, l) += 1;
    // Elo: the expected chance that the winner wins, and the update (in time order).
    const double expected = 1.0 / (1.0 + std::pow(10.0, (elo(l) - elo(w)) / 400.0));
    elo(w) += o.elo_k * (1 - expected);
    elo(l) -= o.elo_k * (1 - expected);
  }
  const Eigen::VectorXd ds = DavidsScores(wins);
  std::vector<DominanceRow> rows(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    rows[i].bird = order.birds[i].id;
    rows[i].davids_score = ds(i);
    rows[i].elo = elo(i);
  }
  auto rank_by = [&](auto key, auto set_rank) {
    std::vector<Eigen::Index> idx(n);
    std::iota(idx.begin(), idx.end(), 0);
    std::stable_sort(idx.begin(), idx.end(), [&](Eigen::Index a, Eigen::Index b) {
      if (key(rows[a]) != key(rows[b])) return key(rows[a]) > key(rows[b]);
      return rows[a].bird < rows[b].bird;
    });
    for (Eigen::Index r = 0; r < n; ++r) set_rank(rows[idx[r]], static_cast<int>(r + 1));
  };
  rank_by([](const DominanceRow& r) { return r.davids_score; },
          [](DominanceRow& r, int k) { r.rank_davids = k; });
  rank_by([](const DominanceRow& r) { return r.elo; },
          [](DominanceRow& r, int k) { r.rank_elo = k; });
  return rows;
}

Association AssociationNetwork(const SocialInput& input, const SocialOptions& o, double t0,
                               double t1) {
  Association a;
  a.order = MalesFirst(input.birds);
  const auto n = static_cast<Eigen::Index>(a.order.birds.size());
  // Sampled every step: which birds are perched (observed) and where.
  double first = 1e300, last = -1e300;
  for (const auto& p : input.periods) {
    first = std::min(first, p.start.value() / input.fps);
    last = std::max(last, p.end.value() / input.fps);
  }
  first = std::max(first, t0);
  last = std::min(last, t1);
  struct Span {
    double t0, t1;
    const StationaryPeriod* p;
  };
  std::vector<std::vector<Span>> spans(n);
  for (const auto& p : input.periods) {
    spans[a.order.index_of[p.bird.value()]].push_back(
        {p.start.value() / input.fps, p.end.value() / input.fps, &p});
  }
  for (auto& s : spans) {
    std::sort(s.begin(), s.end(), [](const Span& x, const Span& y) { return x.t0 < y.t0; });
  }
  Eigen::MatrixXd together = Eigen::MatrixXd::Zero(n, n), apart = together, alone = together;
  std::vector<std::size_t> cursor(n, 0);
  std::vector<Eigen::Vector3d> where(n);
  std::vector<bool> seen(n);
  for (double t = first; t <= last; t += o.association_step_s) {
    for (Eigen::Index i = 0; i < n; ++i) {
      auto& c = cursor[i];
      while (c < spans[i].size() && spans[i][c].t1 < t) ++c;
      seen[i] = c < spans[i].size() && spans[i][c].t0 <= t;
      if (seen[i]) {
        const Span& s = spans[i][c];
        const double u = s.t1 > s.t0 ? (t - s.t0) / (s.t1 - s.t0) : 0.0;
        where[i] = s.p->start_position + u * (s.p->end_position - s.p->start_position);
      }
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = i + 1; j < n; ++j) {
        if (seen[i] && seen[j]) {
          ((where[i] - where[j]).norm() <= o.interaction_distance_m ? together : apart)(i, j) += 1;
        } else if (seen[i] || seen[j]) {
          alone(i, j) += 1;
        }
      }
    }
  }
  // SRI = x / (x + y_ab + y_a + y_b): together / (together + apart + seen alone).
  a.sri = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const double denominator = together(i, j) + apart(i, j) + alone(i, j);
      a.sri(i, j) = a.sri(j, i) = denominator > 0 ? together(i, j) / denominator : 0.0;
    }
  }
  a.strength = a.sri.rowwise().sum();
  a.eigenvector = Eigen::VectorXd::Zero(n);
  if (n > 0 && a.sri.maxCoeff() > 0) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(a.sri);
    Eigen::VectorXd v = solver.eigenvectors().col(n - 1).cwiseAbs();  // Perron vector
    a.eigenvector = v / v.maxCoeff();
  }
  return a;
}

}  // namespace aviary
