// The social analysis on synthetic annotations of 15 birds: a 15-minute segment (the paper's
// unit) against 1 hour and a 16-hour recording day, to show how the cost grows. Annotations are
// drawn directly (perching periods at 20 perch spots, songs by the males): the simulator
// would need gigabytes to hold a whole day of poses.
#include <random>

#include <benchmark/benchmark.h>

#include "aviary/social/social.h"

namespace aviary {
namespace {

SocialInput SyntheticDay(double seconds, unsigned seed) {
  constexpr double kFps = 40;
  std::mt19937 rng(seed);
  std::lognormal_distribution<double> stay(std::log(17.6), 1.4);
  std::uniform_real_distribution<double> flight(0.8, 4.0), u(0, 1);
  std::vector<Eigen::Vector3d> spots;
  for (int i = 0; i < 20; ++i) spots.emplace_back(0.3 + 0.28 * i, 0.8 + 0.8 * (i % 2), 2.0);
  SocialInput in;
  in.fps = kFps;
  in.last_frame = static_cast<long>(seconds * kFps) - 1;
  for (int b = 0; b < 15; ++b) {
    in.birds.push_back({bird_t(b), "bird" + std::to_string(b), b < 6 ? Sex::kMale : Sex::kFemale});
    double t = u(rng) * 10;
    while (t < seconds) {
      const double end = std::min(seconds - 1.0 / kFps, t + stay(rng));
      StationaryPeriod p;
      p.bird = bird_t(b);
      p.start = frame_t(static_cast<long>(t * kFps));
      p.end = frame_t(std::max(p.start.value(), static_cast<long>(end * kFps)));
      const Eigen::Vector3d at = spots[rng() % spots.size()] + Eigen::Vector3d(u(rng) * 0.2, 0, 0);
      p.start_position = p.end_position = at;
      p.source = "synthetic";
      in.periods.push_back(p);
      if (b < 6) {
        for (double s = t + 2; s < end; s += 5 + 20 * u(rng)) {
          in.songs.push_back({bird_t(b), frame_t(static_cast<long>(s * kFps)), "synthetic"});
        }
      }
      t = end + flight(rng);
    }
  }
  return in;
}

void BM_SocialAnalysis(benchmark::State& state) {
  const SocialInput in = SyntheticDay(static_cast<double>(state.range(0)), 1);
  const SocialOptions o;
  for (auto _ : state) {
    const InteractionSet set = DetectInteractions(in, o);
    const auto bonds = FindPairBonds(in, set, o);
    benchmark::DoNotOptimize(TransitionEthograms(in, set, bonds, o));
    benchmark::DoNotOptimize(Dominance(in, set, o));
    benchmark::DoNotOptimize(AssociationNetwork(in, o));
  }
  state.counters["periods"] = static_cast<double>(in.periods.size());
  state.counters["songs"] = static_cast<double>(in.songs.size());
}
BENCHMARK(BM_SocialAnalysis)->Arg(900)->Arg(3600)->Arg(16 * 3600)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace aviary

BENCHMARK_MAIN();
