// Exact combination of independent renders of the same image. Each input gives, per pixel, a
// sample count n, a mean m and an unbiased sample variance s^2; the merge is the render of all
// samples together: count sum(n), mean sum(n m) / sum(n), and the pooled variance of Chan,
// Golub and LeVeque ("Algorithms for computing the sample variance", 1979):
//   (N - 1) s^2 = sum (n_k - 1) s_k^2 + sum n_k (m_k - m)^2.
// Parts and AOVs are count-weighted means like the radiance.
#pragma once

#include <vector>

#include "film/film.h"

namespace paprsek {

/// All inputs must have the same size (checked by the caller). A layer missing from any input
/// is missing from the result.
FilmSnapshot mergeSnapshots(const std::vector<const FilmSnapshot*>& parts);

}  // namespace paprsek
