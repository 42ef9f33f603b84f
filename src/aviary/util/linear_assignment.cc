#include "aviary/util/linear_assignment.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "aviary/util/error.h"

namespace aviary {
namespace {

// Rows <= cols. Potentials u (rows) and v (cols) keep every reduced cost
// cost(i, j) - u(i) - v(j) >= 0; each row is added by a Dijkstra-like search for the cheapest
// augmenting path in reduced costs. Index 0 of the 1-based arrays is a virtual column that
// holds the row being inserted.
std::vector<int> SolveWide(const Eigen::MatrixXd& cost) {
  const int n = static_cast<int>(cost.rows()), m = static_cast<int>(cost.cols());
  const double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<int> row_of_col(m + 1, 0), way(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    row_of_col[0] = i;
    int j0 = 0;
    std::vector<double> min_reduced(m + 1, kInf);
    std::vector<char> used(m + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = row_of_col[j0];
      double delta = kInf;
      int j1 = -1;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double reduced = cost(i0 - 1, j - 1) - u[i0] - v[j];
        if (reduced < min_reduced[j]) {
          min_reduced[j] = reduced;
          way[j] = j0;
        }
        if (min_reduced[j] < delta) {
          delta = min_reduced[j];
          j1 = j;
        }
      }
      AVIARY_CHECK(j1 > 0);
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[row_of_col[j]] += delta;
          v[j] -= delta;
        } else {
          min_reduced[j] -= delta;
        }
      }
      j0 = j1;
    } while (row_of_col[j0] != 0);
    do {  // flip the augmenting path
      const int j1 = way[j0];
      row_of_col[j0] = row_of_col[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> col_of_row(n, -1);
  for (int j = 1; j <= m; ++j) {
    if (row_of_col[j] != 0) col_of_row[row_of_col[j] - 1] = j - 1;
  }
  return col_of_row;
}

}  // namespace

std::vector<int> MinCostAssignment(const Eigen::MatrixXd& cost) {
  AVIARY_CHECK(cost.allFinite());
  if (cost.rows() == 0 || cost.cols() == 0) return std::vector<int>(cost.rows(), -1);
  if (cost.rows() <= cost.cols()) return SolveWide(cost);
  const std::vector<int> row_of_col = SolveWide(cost.transpose());
  std::vector<int> col_of_row(cost.rows(), -1);
  for (int j = 0; j < static_cast<int>(row_of_col.size()); ++j) col_of_row[row_of_col[j]] = j;
  return col_of_row;
}

std::vector<int> MaxCardinalityMinCostAssignment(const Eigen::MatrixXd& cost) {
  if (cost.rows() == 0 || cost.cols() == 0) return std::vector<int>(cost.rows(), -1);
  // A forbidden pair costs more than the gap between any two pairings of allowed ones: with
  // r = min(rows, cols) pairs and |allowed cost| < c, pairings differ by less than 2 r c, so
  // one more forbidden pair never pays for itself and the solver maximizes allowed pairs.
  double c = 1.0;
  for (Eigen::Index i = 0; i < cost.size(); ++i) {
    if (std::isfinite(cost(i))) c = std::max(c, std::abs(cost(i)) + 1.0);
  }
  const double r = static_cast<double>(std::min(cost.rows(), cost.cols()));
  const double forbidden = 2.0 * r * c + 1.0;
  const Eigen::MatrixXd dense =
      cost.unaryExpr([forbidden](double x) { return std::isfinite(x) ? x : forbidden; });
  std::vector<int> col_of_row = MinCostAssignment(dense);
  for (int i = 0; i < static_cast<int>(col_of_row.size()); ++i) {
    if (col_of_row[i] >= 0 && !std::isfinite(cost(i, col_of_row[i]))) col_of_row[i] = -1;
  }
  return col_of_row;
}

}  // namespace aviary
