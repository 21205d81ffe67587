// Values over a two-dimensional grid of parameters (a stability map over
// (lambda1, kD), ...): the axis values and one value per cell, read and
// written by cell, never by a flattened index.
#pragma once

#include <cassert>
#include <cstddef>
#include <utility>
#include <vector>

namespace cleggtune {

template <typename T>
class Grid2D {
 public:
  Grid2D() = default;
  // rows() = row_values.size(), cols() = col_values.size(), every cell `fill`.
  Grid2D(std::vector<double> row_values, std::vector<double> col_values, const T& fill = T{})
      : row_values_(std::move(row_values)),
        col_values_(std::move(col_values)),
        values_(row_values_.size() * col_values_.size(), fill) {}

  std::size_t rows() const { return row_values_.size(); }
  std::size_t cols() const { return col_values_.size(); }
  std::size_t size() const { return values_.size(); }
  bool empty() const { return values_.empty(); }

  // The parameter values along each axis.
  const std::vector<double>& row_values() const { return row_values_; }
  const std::vector<double>& col_values() const { return col_values_; }

  T& At(std::size_t row, std::size_t col) {
    assert(row < rows() && col < cols());
    return values_[row * cols() + col];
  }
  const T& At(std::size_t row, std::size_t col) const {
    assert(row < rows() && col < cols());
    return values_[row * cols() + col];
  }

  // Every cell, row by row (the row-major order of a written-out grid).
  const std::vector<T>& values() const { return values_; }

  bool operator==(const Grid2D& other) const = default;

 private:
  std::vector<double> row_values_;
  std::vector<double> col_values_;
  std::vector<T> values_;
};

}  // namespace cleggtune
