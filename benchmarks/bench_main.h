// A main() for the benchmark programs: `--smoke` runs every benchmark once on tiny inputs (the
// CTest smoke test, so they cannot rot); without it, defaults suited to this noisy shared
// machine are added unless given: 5 repetitions, randomly interleaved so that the two sides
// of every ratio see the same machine load, medians reported. `--scenes a,b` picks scenes.
#pragma once

#include <benchmark/benchmark.h>

#include <functional>
#include <string>
#include <vector>

namespace paprsek::bench {

/// Median (or the only) value of a counter per benchmark name, as the reporter saw them.
struct Results {
  double get(const std::string& name, const std::string& counter) const;
  bool has(const std::string& name) const;
  std::vector<std::pair<std::string, benchmark::UserCounters>> runs;
};

/// Parses the flags, calls `registerAll(scenes)`, runs, then `summary(results)` (to print
/// ratios). Returns the exit code.
int benchMain(int argc, char** argv,
              const std::function<void(const std::vector<std::string>& scenes)>& registerAll,
              const std::function<void(const Results&)>& summary);

}  // namespace paprsek::bench
