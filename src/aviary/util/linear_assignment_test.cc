#include "aviary/util/linear_assignment.h"

#include <cmath>
#include <limits>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "aviary/util/error.h"

namespace aviary {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Best {
  int pairs = -1;
  double cost = kInf;
};

// Exhaustive search over every partial injection of rows into columns: the reference the
// solver is checked against (tiny sizes only). With `max_cardinality`, pairings with more
// allowed (finite) pairs win first; without it, every row of the smaller side is paired.
void Search(const Eigen::MatrixXd& cost, int row, std::vector<char>& used, int pairs, double total,
            bool max_cardinality, Best* best) {
  if (row == cost.rows()) {
    const int needed = static_cast<int>(std::min(cost.rows(), cost.cols()));
    if (!max_cardinality && pairs != needed) return;
    if (pairs > best->pairs || (pairs == best->pairs && total < best->cost)) {
      best->pairs = pairs;
      best->cost = total;
    }
    return;
  }
  Search(cost, row + 1, used, pairs, total, max_cardinality, best);  // row left unpaired
  for (int j = 0; j < cost.cols(); ++j) {
    if (used[j] || !std::isfinite(cost(row, j))) continue;
    used[j] = 1;
    Search(cost, row + 1, used, pairs + 1, total + cost(row, j), max_cardinality, best);
    used[j] = 0;
  }
}

Best BruteForce(const Eigen::MatrixXd& cost, bool max_cardinality) {
  Best best;
  std::vector<char> used(cost.cols(), 0);
  Search(cost, 0, used, 0, 0.0, max_cardinality, &best);
  return best;
}

// Checks that `col_of_row` is a valid pairing of allowed entries and returns its size/cost.
Best Evaluate(const Eigen::MatrixXd& cost, const std::vector<int>& col_of_row) {
  EXPECT_EQ(col_of_row.size(), static_cast<std::size_t>(cost.rows()));
  Best result{0, 0.0};
  std::set<int> cols;
  for (int i = 0; i < static_cast<int>(col_of_row.size()); ++i) {
    const int j = col_of_row[i];
    if (j < 0) continue;
    EXPECT_LT(j, cost.cols());
    EXPECT_TRUE(cols.insert(j).second) << "column " << j << " used twice";
    EXPECT_TRUE(std::isfinite(cost(i, j)));
    ++result.pairs;
    result.cost += cost(i, j);
  }
  return result;
}

TEST(LinearAssignment, HandWorkedThreeByThree) {
  // The six permutations cost: (0,1,2) 4+0+2=6, (0,2,1) 4+5+2=11, (1,0,2) 1+2+2=5,
  // (1,2,0) 1+5+3=9, (2,0,1) 3+2+2=7, (2,1,0) 3+0+3=6. The unique optimum is (1,0,2); a greedy
  // solver that first takes the cheapest entry (the 0 at row 1, col 1) ends at 6.
  Eigen::MatrixXd cost(3, 3);
  cost << 4, 1, 3,  //
      2, 0, 5,      //
      3, 2, 2;
  EXPECT_EQ(MinCostAssignment(cost), (std::vector<int>{1, 0, 2}));
}

TEST(LinearAssignment, ForbiddenPairsMaximizeTheNumberOfPairsFirst) {
  // Pairing (0,0) alone costs 0.1, but (0,1)+(1,0) pairs both rows: two pairs beat one.
  Eigen::MatrixXd cost(2, 2);
  cost << 0.1, 0.9,  //
      0.8, kInf;
  EXPECT_EQ(MaxCardinalityMinCostAssignment(cost), (std::vector<int>{1, 0}));
  cost << kInf, kInf, kInf, kInf;
  EXPECT_EQ(MaxCardinalityMinCostAssignment(cost), (std::vector<int>{-1, -1}));
  EXPECT_TRUE(MinCostAssignment(Eigen::MatrixXd(0, 3)).empty());
  EXPECT_EQ(MinCostAssignment(Eigen::MatrixXd(2, 0)), (std::vector<int>{-1, -1}));
  EXPECT_THROW(MinCostAssignment(cost), InternalError);
}

// Random cases (seeded) of every shape up to 6 x 6, against exhaustive search. Integer costs
// make ties common, which is where a broken potential update would show.
TEST(LinearAssignment, AgreesWithBruteForceOnRandomCases) {
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> real(-2.0, 5.0);
  std::uniform_int_distribution<int> small_int(0, 4);
  std::bernoulli_distribution forbid(0.3);
  int checked = 0;
  for (int rows = 1; rows <= 6; ++rows) {
    for (int cols = 1; cols <= 6; ++cols) {
      for (int trial = 0; trial < 25; ++trial) {
        Eigen::MatrixXd cost(rows, cols);
        for (int i = 0; i < rows; ++i) {
          for (int j = 0; j < cols; ++j) cost(i, j) = trial % 2 ? real(rng) : small_int(rng);
        }
        const Best dense_best = BruteForce(cost, false);
        const Best dense = Evaluate(cost, MinCostAssignment(cost));
        EXPECT_EQ(dense.pairs, std::min(rows, cols));
        EXPECT_NEAR(dense.cost, dense_best.cost, 1e-9) << rows << "x" << cols << "\n" << cost;

        for (int i = 0; i < rows; ++i) {
          for (int j = 0; j < cols; ++j) {
            if (forbid(rng)) cost(i, j) = trial % 3 ? kInf : std::nan("");
          }
        }
        const Best sparse_best = BruteForce(cost, true);
        const Best sparse = Evaluate(cost, MaxCardinalityMinCostAssignment(cost));
        EXPECT_EQ(sparse.pairs, sparse_best.pairs) << rows << "x" << cols << "\n" << cost;
        EXPECT_NEAR(sparse.cost, sparse_best.cost, 1e-9) << rows << "x" << cols << "\n" << cost;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 36 * 25);
}

}  // namespace
}  // namespace aviary
