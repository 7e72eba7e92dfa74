// Multiple importance sampling weights (Veach & Guibas 1995). Both densities must be in the same
// measure (here: solid angle) and already include how often each technique is used (light-pick
// probability, Russian-roulette survival probability): w_a = f(p_a) / (f(p_a) + f(p_b)).
#pragma once

#include <cmath>

#include "core/settings.h"

namespace paprsek {

inline float misWeight(float pdfA, float pdfB, MisHeuristic h) {
  if (h == MisHeuristic::Power) {
    pdfA *= pdfA;
    pdfB *= pdfB;
  }
  if (std::isinf(pdfA)) return std::isinf(pdfB) ? 0.5f : 1.f;
  const float sum = pdfA + pdfB;
  return sum > 0.f ? pdfA / sum : 0.f;
}

}  // namespace paprsek
