// For bench/dbscan_vs_sklearn.py: reads the x y z of an ASCII PLY (aviary reconstruct
// --points-out), clusters them with Aviary's DBSCAN, writes one label per line to OUT and
// prints the best time of REPEAT runs. Usage: dump_dbscan CLOUD.ply EPS MIN_SAMPLES OUT [REPEAT]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "aviary/reconstruct/dbscan.h"

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: %s CLOUD.ply EPS MIN_SAMPLES OUT [REPEAT]\n", argv[0]);
    return 2;
  }
  std::ifstream in(argv[1]);
  std::string line;
  while (std::getline(in, line) && line != "end_header") {
  }
  std::vector<Eigen::Vector3f> points;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    float x, y, z;
    if (s >> x >> y >> z) points.emplace_back(x, y, z);
  }
  const aviary::DbscanOptions options{std::stod(argv[2]), std::stoi(argv[3])};
  const int repeat = argc > 5 ? std::stoi(argv[5]) : 5;
  std::vector<int> labels;
  double best = 1e30;
  for (int k = 0; k < repeat; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    labels = aviary::Dbscan(points, options);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::ofstream out(argv[4]);
  for (int l : labels) out << l << '\n';
  std::printf("%zu points, best of %d: %.3f ms\n", points.size(), repeat, best * 1e3);
  return 0;
}
