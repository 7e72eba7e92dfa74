// How much of a measured error is the reference's own noise. For an unbiased image I and an
// independent reference R of the same quantity, E[(I - R)^2] = Var(I) + Var(R), so the error
// curves flatten at the reference's variance of the mean: per pixel and channel
// s^2 / n, from the reference's variance and spp layers. This is that floor in the relMSE
// metric (error_metrics.h): mean (s^2 / n) / (ref^2 + 0.01).
#pragma once

#include <optional>

#include "film/film.h"

namespace paprsek {

/// nullopt if the reference has no variance or spp layer.
std::optional<double> referenceNoiseRelMse(const FilmSnapshot& ref);
/// The same floor in plain MSE: mean s^2 / n.
std::optional<double> referenceNoiseMse(const FilmSnapshot& ref);

}  // namespace paprsek
