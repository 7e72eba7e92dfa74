// Convergence bookkeeping for `paprsek converge`: error against time for several settings
// configurations, and the three outputs made from it: a CSV of every measurement, a markdown
// table of efficiency = 1 / (relMSE x seconds) (the lecture's eps = 1 / (V T), with relMSE
// standing in for V) with each configuration's ratio to the best, and a gnuplot script for
// the log-log plot of relMSE against seconds.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/settings.h"
#include "metrics/error_metrics.h"

namespace paprsek {

struct ConvergencePoint {
  double seconds = 0;  ///< rendering time only (metric computation excluded)
  int spp = 0;
  ErrorMetrics error;
  uint64_t invalidSamples = 0;  ///< NaN/Inf samples the film dropped
};

struct ConvergenceCurve {
  std::string label;                 ///< the configuration as given, e.g. "direct=bsdf"
  std::vector<SettingField> config;  ///< its parsed fields
  std::vector<ConvergencePoint> points;
};

/// Parses "key=value key=value ..." (RenderSettings keys, see settings.h). Returns the
/// problem, or an empty string on success.
std::string parseConfig(const std::string& text, std::vector<SettingField>& out);

/// 1 / (relMSE x seconds) of a point; 0 when either is zero.
double efficiency(const ConvergencePoint& p);

/// Context printed with the table.
struct ConvergenceInfo {
  std::string scene;
  std::string reference;
  std::string referenceSpp;
  double timeBudget = 0;  ///< seconds per configuration (0: none, see sppBudget)
  int sppBudget = 0;      ///< spp per configuration when there is no time budget
  int threads = 0;
  std::optional<double> referenceNoiseRelMse;  ///< the floor the curves flatten at
  std::string referenceNoiseBasis;             ///< what that figure rests on (may be empty)
};

/// Columns: config, seconds, spp, mse, relmse, relae, ae, nonfinite_pixels, invalid_samples.
std::string convergenceCsv(const std::vector<ConvergenceCurve>& curves);
/// One row per configuration from its last (longest) point, best efficiency first. Besides
/// the efficiency it shows relMSE x spp, the error per sample without the time: on a shared
/// machine the seconds carry the other processes' load, the samples do not.
std::string efficiencyMarkdown(const std::vector<ConvergenceCurve>& curves,
                               const ConvergenceInfo& info);
/// A self-contained gnuplot script (data inline) that writes `pngPath`.
std::string gnuplotScript(const std::vector<ConvergenceCurve>& curves, const ConvergenceInfo& info,
                          const std::string& pngPath);

}  // namespace paprsek
