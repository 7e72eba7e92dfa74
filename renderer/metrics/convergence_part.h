// One configuration's share of a convergence sweep run as separate jobs (`paprsek converge
// --only I`, e.g. one task of a job array): its curve, the list of every configuration of the
// sweep and the table's context, as JSON. `converge --combine` reads the parts of all
// configurations and writes exactly what one `converge` of them all writes. Numbers keep full
// double precision, so the combined table is the one-machine table of the same measurements.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "metrics/convergence.h"

namespace paprsek {

/// A part file that cannot be read; the message names the file, the field and the problem.
class ConvergencePartError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ConvergencePart {
  int index = 0;                     ///< which configuration of `configs` this is
  std::vector<std::string> configs;  ///< every configuration of the sweep, as given
  ConvergenceInfo info;
  ConvergenceCurve curve;  ///< label = configs[index]; `config` is re-parsed when read
};

std::string convergencePartJson(const ConvergencePart& part);
/// `source` names the file in messages. Throws ConvergencePartError.
ConvergencePart parseConvergencePart(const std::string& text, const std::string& source);

/// The curves of a complete set of parts, in configuration order, and their common context.
/// Throws ConvergencePartError when the parts are of different sweeps (configurations, scene,
/// reference, budget), when one configuration appears twice, or when some are missing (named).
struct CombinedConvergence {
  std::vector<ConvergenceCurve> curves;
  ConvergenceInfo info;
};
CombinedConvergence combineConvergenceParts(const std::vector<ConvergencePart>& parts,
                                            const std::vector<std::string>& sources);

}  // namespace paprsek
