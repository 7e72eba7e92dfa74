#include "bench_main.h"

#include <cstdio>
#include <cstring>
#include <sstream>

#include "bench_scenes.h"

namespace paprsek::bench {
namespace {

class CollectingReporter : public benchmark::ConsoleReporter {
 public:
  CollectingReporter(Results& r, OutputOptions options) : ConsoleReporter(options), results_(r) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      const bool single = run.run_type == Run::RT_Iteration && run.repetitions <= 1;
      if (median || single) results_.runs.emplace_back(run.run_name.function_name, run.counters);
    }
  }

 private:
  Results& results_;
};

}  // namespace

double Results::get(const std::string& name, const std::string& counter) const {
  for (auto it = runs.rbegin(); it != runs.rend(); ++it)
    if (it->first == name) {
      const auto c = it->second.find(counter);
      return c == it->second.end() ? 0.0 : double(c->second.value);
    }
  return 0.0;
}

bool Results::has(const std::string& name) const {
  for (const auto& r : runs)
    if (r.first == name) return true;
  return false;
}

int benchMain(int argc, char** argv,
              const std::function<void(const std::vector<std::string>&)>& registerAll,
              const std::function<void(const Results&)>& summary) {
  std::vector<std::string> args(argv, argv + argc);
  std::vector<std::string> scenes = benchSceneNames();
  bool smoke = false;
  std::vector<std::string> rest;
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--smoke") {
      smoke = true;
    } else if (args[i].rfind("--scenes=", 0) == 0) {
      scenes.clear();
      std::stringstream ss(args[i].substr(9));
      for (std::string s; std::getline(ss, s, ',');) scenes.push_back(s);
    } else {
      rest.push_back(args[i]);
    }
  }
  const auto given = [&](const char* flag) {
    for (const std::string& a : rest)
      if (a.rfind(flag, 0) == 0) return true;
    return false;
  };
  setSmokeMode(smoke);
  if (smoke) {
    rest.push_back("--benchmark_min_time=0.001");
    rest.push_back("--benchmark_repetitions=1");
  } else {
    if (!given("--benchmark_repetitions")) rest.push_back("--benchmark_repetitions=5");
    if (!given("--benchmark_enable_random_interleaving"))
      rest.push_back("--benchmark_enable_random_interleaving=true");
    if (!given("--benchmark_report_aggregates_only"))
      rest.push_back("--benchmark_report_aggregates_only=true");
    if (!given("--benchmark_min_time")) rest.push_back("--benchmark_min_time=0.5");
  }
  std::vector<char*> cargs;
  for (std::string& a : rest) cargs.push_back(a.data());
  int cargc = int(cargs.size());
  benchmark::Initialize(&cargc, cargs.data());
  if (benchmark::ReportUnrecognizedArguments(cargc, cargs.data())) return 2;
  registerAll(scenes);
  Results results;
  // Colour unless --benchmark_color=false (the flag only configures the default reporter).
  const bool colour = !given("--benchmark_color=false") && !given("--benchmark_color=no");
  CollectingReporter reporter(results, colour ? benchmark::ConsoleReporter::OO_ColorTabular
                                              : benchmark::ConsoleReporter::OO_Tabular);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  summary(results);
  return 0;
}

}  // namespace paprsek::bench
