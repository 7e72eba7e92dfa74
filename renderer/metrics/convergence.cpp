#include "metrics/convergence.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace paprsek {
namespace {

std::string num(double v, const char* f = "%.6g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// Quotes a CSV field if it needs it (RFC 4180).
std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) (out += c) += c == '"' ? "\"" : "";
  return out + "\"";
}

std::string gnuplotString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string parseConfig(const std::string& text, std::vector<SettingField>& out) {
  std::istringstream in(text);
  std::string word;
  RenderSettings probe;
  out.clear();
  while (in >> word) {
    const size_t eq = word.find('=');
    if (eq == std::string::npos || eq == 0)
      return "'" + word + "' is not key=value (e.g. direct=mis)";
    const std::string key = word.substr(0, eq), value = word.substr(eq + 1);
    const std::string err = setField(probe, key, value);
    if (!err.empty()) return key + ": " + err;
    out.push_back({key, value});
  }
  if (out.empty()) return "empty configuration";
  return {};
}

double efficiency(const ConvergencePoint& p) {
  const double d = p.error.relMse * p.seconds;
  return d > 0 ? 1.0 / d : 0.0;
}

std::string convergenceCsv(const std::vector<ConvergenceCurve>& curves) {
  std::string out = "config,seconds,spp,mse,relmse,relae,ae,nonfinite_pixels,invalid_samples\n";
  for (const ConvergenceCurve& c : curves)
    for (const ConvergencePoint& p : c.points)
      out += csvField(c.label) + "," + num(p.seconds) + "," + std::to_string(p.spp) + "," +
             num(p.error.mse) + "," + num(p.error.relMse) + "," + num(p.error.relAe) + "," +
             num(p.error.ae) + "," + std::to_string(p.error.nonFinite) + "," +
             std::to_string(p.invalidSamples) + "\n";
  return out;
}

std::string efficiencyMarkdown(const std::vector<ConvergenceCurve>& curves,
                               const ConvergenceInfo& info) {
  struct Row {
    const ConvergenceCurve* curve;
    const ConvergencePoint* last;
    double eff;
  };
  std::vector<Row> rows;
  double best = 0;
  for (const ConvergenceCurve& c : curves) {
    if (c.points.empty()) continue;
    rows.push_back({&c, &c.points.back(), efficiency(c.points.back())});
    best = std::max(best, rows.back().eff);
  }
  std::stable_sort(rows.begin(), rows.end(),
                   [](const Row& a, const Row& b) { return a.eff > b.eff; });
  const std::string budget = info.timeBudget > 0 || info.sppBudget <= 0
                                 ? num(info.timeBudget, "%g") + " s"
                                 : std::to_string(info.sppBudget) + " spp";
  std::string out = "Scene `" + info.scene + "`, reference `" + info.reference + "` (" +
                    info.referenceSpp + " spp), " + budget + " per configuration, " +
                    std::to_string(info.threads) + " thread(s)";
  if (info.referenceNoiseRelMse)
    out += "; the reference's own noise is relMSE " + num(*info.referenceNoiseRelMse, "%.2e") +
           (info.referenceNoiseBasis.empty() ? "" : " (" + info.referenceNoiseBasis + ")");
  out += ".\n\n";
  out += "| configuration | spp | seconds | relMSE | MSE | relAE | NaN/Inf | relMSE x spp | "
         "efficiency 1/(relMSE s) | vs best |\n";
  out += "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Row& r : rows) {
    const ConvergencePoint& p = *r.last;
    out += "| `" + r.curve->label + "` | " + std::to_string(p.spp) + " | " +
           num(p.seconds, "%.2f") + " | " + num(p.error.relMse, "%.3e") + " | " +
           num(p.error.mse, "%.3e") + " | " + num(p.error.relAe, "%.3e") + " | " +
           std::to_string(p.error.nonFinite + p.invalidSamples) + " | " +
           num(p.error.relMse * p.spp, "%.3g") + " | " + num(r.eff, "%.4g") +
           " | " + (best > 0 ? num(r.eff / best, "%.3f") : std::string("-")) + " |\n";
  }
  return out;
}

std::string gnuplotScript(const std::vector<ConvergenceCurve>& curves, const ConvergenceInfo& info,
                          const std::string& pngPath) {
  std::string out;
  out += "# Error against time, written by paprsek converge. Run: gnuplot THIS_FILE\n";
  out += "set terminal pngcairo size 800,720 noenhanced font \"sans,10\"\n";
  out += "set output " + gnuplotString(pngPath) + "\n";
  out += "set title " +
         gnuplotString(info.scene + ": relMSE against render time (" +
                       std::to_string(info.threads) + " threads)") +
         "\n";
  out += "set logscale xy\nset format x \"%g\"\nset format y \"%.0e\"\n";
  out += "set xlabel \"seconds\"\nset ylabel \"relMSE\"\nset grid\n";
  // Below the plot, not over it: a dozen curve labels would hide the curves.
  out += "set key below box\n";
  for (size_t i = 0; i < curves.size(); ++i) {
    out += "$c" + std::to_string(i) + " << EOD\n";
    for (const ConvergencePoint& p : curves[i].points)
      if (p.seconds > 0 && p.error.relMse > 0)
        out += num(p.seconds, "%.6g") + " " + num(p.error.relMse, "%.6g") + "\n";
    out += "EOD\n";
  }
  std::string plot = "plot ";
  for (size_t i = 0; i < curves.size(); ++i) {
    if (curves[i].points.empty()) continue;
    if (plot.size() > 5) plot += ", \\\n     ";
    // Twelve distinguishable colours, then dashes; a point shape per curve.
    static const char* const kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                           "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                                           "#bcbd22", "#17becf", "#000000", "#aec7e8"};
    plot += "$c" + std::to_string(i) + " using 1:2 with linespoints lw 2 lc rgb \"" +
            kColours[i % 12] + "\" dt " + std::to_string(1 + int(i / 12) % 5) + " pt " +
            std::to_string(1 + int(i) % 13) + " title " + gnuplotString(curves[i].label);
  }
  if (info.referenceNoiseRelMse && *info.referenceNoiseRelMse > 0)
    plot += ", \\\n     " + num(*info.referenceNoiseRelMse, "%.6g") +
            " with lines dt 2 lc rgb \"gray\" title \"reference noise\"";
  return out + plot + "\n";
}

}  // namespace paprsek
