// How much of a measured error is the reference's own noise. For an unbiased image I and an
// independent reference R of the same quantity, E[(I - R)^2] = Var(I) + Var(R), so the error
// curves flatten at the reference's variance of the mean. This is that floor in the relMSE
// metric (error_metrics.h): mean Var(R) / (ref^2 + 0.01). Var(R) per pixel and channel is the
// reference's `meanVariance` layer where it has one (a merge of independently scrambled
// replicates: a direct estimate under any sampler), else s^2 / n from its variance and spp
// layers: exact in expectation for independent samples, an independent-samples estimate for a
// low-discrepancy reference, whose real noise is usually far lower (docs/measurements/
// sampling.md), so there the floor is overstated.
#pragma once

#include <optional>

#include "film/film.h"

namespace paprsek {

/// nullopt if the reference has neither a meanVariance layer nor variance and spp layers.
std::optional<double> referenceNoiseRelMse(const FilmSnapshot& ref);
/// The same floor in plain MSE: mean s^2 / n.
std::optional<double> referenceNoiseMse(const FilmSnapshot& ref);

}  // namespace paprsek
