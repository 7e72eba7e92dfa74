// A discrete 2D distribution over a grid of cells (rows x columns) proportional to non-negative
// weights: a marginal over rows and one conditional over columns per row. Used for
// environment-map importance sampling, where a cell is a texel.
#pragma once

#include <vector>

#include "core/math.h"
#include "sampling/distribution1d.h"

namespace paprsek {

class Distribution2D {
 public:
  Distribution2D() = default;
  /// weights[row * columns + column] >= 0.
  Distribution2D(const std::vector<double>& weights, int columns, int rows);

  /// Picks a cell with probability pmf(); `u` is remapped to uniform [0,1)^2 inside the cell.
  void sample(vec2 u, int& column, int& row, vec2& uInCell) const;
  float pmf(int column, int row) const {
    return marginal_.pmf(uint32_t(row)) * conditional_[size_t(row)].pmf(uint32_t(column));
  }
  int columns() const { return columns_; }
  int rows() const { return rows_; }
  double total() const { return marginal_.total(); }

 private:
  int columns_ = 0, rows_ = 0;
  Distribution1D marginal_;
  std::vector<Distribution1D> conditional_;
};

}  // namespace paprsek
