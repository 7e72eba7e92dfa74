#include "sampling/distribution2d.h"

namespace paprsek {

Distribution2D::Distribution2D(const std::vector<double>& weights, int columns, int rows)
    : columns_(columns), rows_(rows) {
  std::vector<double> rowSums(size_t(rows), 0.0);
  conditional_.reserve(size_t(rows));
  for (int r = 0; r < rows; ++r) {
    const auto begin = weights.begin() + ptrdiff_t(r) * columns;
    const std::vector<double> row(begin, begin + columns);
    for (double w : row) rowSums[size_t(r)] += w;
    conditional_.emplace_back(row);
  }
  marginal_ = Distribution1D(rowSums);
}

void Distribution2D::sample(vec2 u, int& column, int& row, vec2& uInCell) const {
  row = int(marginal_.sample(u.y, &uInCell.y));
  column = int(conditional_[size_t(row)].sample(u.x, &uInCell.x));
}

}  // namespace paprsek
