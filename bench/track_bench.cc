// Tracking time per frame for 15, 50 and 100 simultaneous birds: simulated candidates along
// random smooth 3D flight paths in the 6 x 2.4 x 2.4 m aviary at 40 Hz, with 1.5 cm noise,
// 5% misses and 0.3 ghosts a frame; the whole tracker (LPT + re-tracking + track assembly)
// through the streaming API. Second argument 1: with the RestJoiner after it (rests,
// landings and take-offs joined), as `aviary track` and `aviary run` run it; 0, the tracker
// alone, is the baseline in the same process.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "aviary/track/departures.h"
#include "aviary/track/track.h"

namespace {

std::vector<aviary::CandidateFrame> Scene(int birds, int frames, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.015);
  std::poisson_distribution<int> ghosts(0.3);
  struct Path {
    double f[3][3], p[3][3];  // per axis: three sinusoids' frequencies (rad/s) and phases
  };
  std::vector<Path> paths(birds);
  for (auto& path : paths) {
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k < 3; ++k) {
        path.f[a][k] = 0.2 + 1.2 * u(rng);
        path.p[a][k] = 6.283 * u(rng);
      }
    }
  }
  const double size[3] = {6.0, 2.4, 2.4};
  std::vector<aviary::CandidateFrame> out(frames);
  for (int f = 0; f < frames; ++f) {
    out[f].frame = aviary::frame_t(f);
    const double t = f / 40.0;
    for (const auto& path : paths) {
      if (u(rng) < 0.05) continue;
      aviary::Candidate c;
      for (int a = 0; a < 3; ++a) {
        double s = 0;
        for (int k = 0; k < 3; ++k) s += std::sin(path.f[a][k] * t + path.p[a][k]) / 3;
        c.position_in_world[a] = size[a] * (0.5 + 0.42 * s) + noise(rng);
      }
      out[f].candidates.push_back(c);
    }
    for (int g = ghosts(rng); g > 0; --g) {
      aviary::Candidate c;
      c.position_in_world = {6 * u(rng), 2.4 * u(rng), 2.4 * u(rng)};
      out[f].candidates.push_back(c);
    }
  }
  return out;
}

void BM_TrackPerFrame(benchmark::State& state) {
  const int birds = static_cast<int>(state.range(0));
  const auto frames = Scene(birds, 4000, 11);
  const aviary::TrackerOptions options;
  aviary::RestOptions rests;
  if (state.range(1) == 0) {
    rests.max_gap = 0;
    rests.flight_gap = 0;
  }
  long tracks = 0;
  for (auto _ : state) {
    aviary::Tracker tracker(options);
    aviary::RestJoiner joiner(rests, options.fps, aviary::TrackerOutputLag(options));
    for (const auto& f : frames) {
      tracker.Push(f);
      tracks += static_cast<long>(joiner.PushFrom(f.frame.value(), tracker).size());
    }
    tracks += static_cast<long>(joiner.FinishFrom(tracker).size());
  }
  // Seconds per frame, printed with an SI prefix (u: microseconds, m: milliseconds).
  state.counters["s_per_frame"] =
      benchmark::Counter(static_cast<double>(frames.size()) * state.iterations(),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["tracks_per_run"] = static_cast<double>(tracks) / state.iterations();
}
BENCHMARK(BM_TrackPerFrame)
    ->ArgsProduct({{15, 50, 100}, {0, 1}})
    ->ArgNames({"birds", "joined"})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
