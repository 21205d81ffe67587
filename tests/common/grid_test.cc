// Grid2D: cells by (row, column), the axis values, row-major write-out.
#include "cleggtune/common/grid.h"

#include <vector>

#include <gtest/gtest.h>

namespace cleggtune {
namespace {

TEST(Grid2D, CellsAreAddressedByRowAndColumnAndWrittenOutRowByRow) {
  Grid2D<int> g({10.0, 20.0}, {1.0, 2.0, 3.0}, -1);
  EXPECT_EQ(g.rows(), 2u);
  EXPECT_EQ(g.cols(), 3u);
  EXPECT_EQ(g.size(), 6u);
  EXPECT_FALSE(g.empty());
  EXPECT_EQ(g.row_values(), (std::vector<double>{10.0, 20.0}));
  EXPECT_EQ(g.col_values(), (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(g.values(), std::vector<int>(6, -1));
  for (std::size_t i = 0; i < g.rows(); ++i)
    for (std::size_t j = 0; j < g.cols(); ++j) g.At(i, j) = static_cast<int>(10 * i + j);
  EXPECT_EQ(g.values(), (std::vector<int>{0, 1, 2, 10, 11, 12}));
  const Grid2D<int>& c = g;
  EXPECT_EQ(c.At(1, 2), 12);
  EXPECT_EQ(c.At(0, 1), 1);
}

TEST(Grid2D, EqualWhenAxesAndCellsAreEqual) {
  Grid2D<double> a({1.0}, {1.0, 2.0}, 0.5);
  Grid2D<double> b = a;
  EXPECT_EQ(a, b);
  b.At(0, 1) = 0.25;
  EXPECT_NE(a, b);
  EXPECT_NE(a, (Grid2D<double>({2.0}, {1.0, 2.0}, 0.5)));  // same cells, other axis
  EXPECT_TRUE(Grid2D<double>().empty());
}

}  // namespace
}  // namespace cleggtune
