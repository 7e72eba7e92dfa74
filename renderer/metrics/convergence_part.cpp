#include "metrics/convergence_part.h"

#include <nlohmann/json.hpp>

namespace paprsek {
namespace {

using nlohmann::json;
constexpr const char* kFormat = "paprsek converge part";
constexpr int kVersion = 1;

/// Reads `obj[key]` as T; throws naming the file and the field.
template <class T>
T field(const json& obj, const char* key, const std::string& where) {
  const auto it = obj.find(key);
  if (it == obj.end()) throw ConvergencePartError(where + ": field '" + key + "' is missing");
  try {
    return it->get<T>();
  } catch (const json::exception&) {
    throw ConvergencePartError(where + ": field '" + key + "' has the wrong type (" +
                               it->type_name() + ")");
  }
}

}  // namespace

std::string convergencePartJson(const ConvergencePart& part) {
  const ConvergenceInfo& in = part.info;
  json info = {{"scene", in.scene},
               {"reference", in.reference},
               {"reference_spp", in.referenceSpp},
               {"time_budget", in.timeBudget},
               {"spp_budget", in.sppBudget},
               {"threads", in.threads},
               {"reference_noise_basis", in.referenceNoiseBasis}};
  info["reference_noise_relmse"] =
      in.referenceNoiseRelMse ? json(*in.referenceNoiseRelMse) : json(nullptr);
  json points = json::array();
  for (const ConvergencePoint& p : part.curve.points)
    points.push_back({{"seconds", p.seconds},
                      {"spp", p.spp},
                      {"mse", p.error.mse},
                      {"relmse", p.error.relMse},
                      {"relae", p.error.relAe},
                      {"ae", p.error.ae},
                      {"pixels", p.error.pixels},
                      {"nonfinite_pixels", p.error.nonFinite},
                      {"invalid_samples", p.invalidSamples}});
  const json doc = {{"format", kFormat},       {"version", kVersion}, {"index", part.index},
                    {"configs", part.configs}, {"info", info},        {"points", points}};
  return doc.dump(1) + "\n";
}

ConvergencePart parseConvergencePart(const std::string& text, const std::string& source) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw ConvergencePartError(source + ": not JSON (byte " + std::to_string(e.byte) + ")");
  }
  if (!doc.is_object() || doc.value("format", "") != kFormat)
    throw ConvergencePartError(source + ": field 'format' is not \"" + kFormat +
                               "\": not a part written by paprsek converge --only");
  if (field<int>(doc, "version", source) != kVersion)
    throw ConvergencePartError(source + ": field 'version' is " +
                               std::to_string(field<int>(doc, "version", source)) +
                               ", this program reads version " + std::to_string(kVersion));
  ConvergencePart part;
  part.index = field<int>(doc, "index", source);
  part.configs = field<std::vector<std::string>>(doc, "configs", source);
  if (part.index < 0 || size_t(part.index) >= part.configs.size())
    throw ConvergencePartError(source + ": field 'index' is " + std::to_string(part.index) +
                               " but there are " + std::to_string(part.configs.size()) +
                               " configurations");
  const json info = field<json>(doc, "info", source);
  const std::string iw = source + ": info";
  ConvergenceInfo& in = part.info;
  in.scene = field<std::string>(info, "scene", iw);
  in.reference = field<std::string>(info, "reference", iw);
  in.referenceSpp = field<std::string>(info, "reference_spp", iw);
  in.timeBudget = field<double>(info, "time_budget", iw);
  in.sppBudget = field<int>(info, "spp_budget", iw);
  in.threads = field<int>(info, "threads", iw);
  in.referenceNoiseBasis = field<std::string>(info, "reference_noise_basis", iw);
  const json noise = field<json>(info, "reference_noise_relmse", iw);
  if (!noise.is_null()) in.referenceNoiseRelMse = field<double>(info, "reference_noise_relmse", iw);

  part.curve.label = part.configs[size_t(part.index)];
  const std::string err = parseConfig(part.curve.label, part.curve.config);
  if (!err.empty())
    throw ConvergencePartError(source + ": configuration '" + part.curve.label + "': " + err);
  const json points = field<json>(doc, "points", source);
  if (!points.is_array()) throw ConvergencePartError(source + ": field 'points' is not a list");
  for (size_t i = 0; i < points.size(); ++i) {
    const std::string pw = source + ": points[" + std::to_string(i) + "]";
    if (!points[i].is_object()) throw ConvergencePartError(pw + " is not an object");
    ConvergencePoint p;
    p.seconds = field<double>(points[i], "seconds", pw);
    p.spp = field<int>(points[i], "spp", pw);
    p.error.mse = field<double>(points[i], "mse", pw);
    p.error.relMse = field<double>(points[i], "relmse", pw);
    p.error.relAe = field<double>(points[i], "relae", pw);
    p.error.ae = field<double>(points[i], "ae", pw);
    p.error.pixels = field<uint64_t>(points[i], "pixels", pw);
    p.error.nonFinite = field<uint64_t>(points[i], "nonfinite_pixels", pw);
    p.invalidSamples = field<uint64_t>(points[i], "invalid_samples", pw);
    part.curve.points.push_back(p);
  }
  if (part.curve.points.empty())
    throw ConvergencePartError(source + ": field 'points' is empty (the run measured nothing)");
  return part;
}

CombinedConvergence combineConvergenceParts(const std::vector<ConvergencePart>& parts,
                                            const std::vector<std::string>& sources) {
  if (parts.empty()) throw ConvergencePartError("no parts to combine");
  const ConvergencePart& a = parts[0];
  const ConvergenceInfo& ai = a.info;
  std::vector<int> from(a.configs.size(), -1);  // which part holds each configuration
  for (size_t i = 0; i < parts.size(); ++i) {
    const ConvergencePart& b = parts[i];
    const ConvergenceInfo& bi = b.info;
    const std::string pair = " is different in " + sources[0] + " and " + sources[i];
    if (b.configs != a.configs)
      throw ConvergencePartError("parts of different sweeps: the list of configurations" + pair);
    const auto differs = [&](const char* what, bool d) {
      if (d) throw ConvergencePartError("parts of different sweeps: " + std::string(what) + pair);
    };
    differs("the scene", bi.scene != ai.scene);
    differs("the reference", bi.reference != ai.reference || bi.referenceSpp != ai.referenceSpp);
    differs("the budget", bi.timeBudget != ai.timeBudget || bi.sppBudget != ai.sppBudget);
    if (from[size_t(b.index)] >= 0)
      throw ConvergencePartError("configuration " + std::to_string(b.index) + " ('" +
                                 a.configs[size_t(b.index)] + "') is in both " +
                                 sources[size_t(from[size_t(b.index)])] + " and " + sources[i]);
    from[size_t(b.index)] = int(i);
  }
  std::string missing;
  for (size_t c = 0; c < from.size(); ++c)
    if (from[c] < 0)
      missing += (missing.empty() ? "" : ", ") + std::to_string(c) + " ('" + a.configs[c] + "')";
  if (!missing.empty())
    throw ConvergencePartError("incomplete: no part for configuration(s) " + missing + " of " +
                               std::to_string(from.size()));
  CombinedConvergence out;
  out.info = ai;
  for (const ConvergencePart& p : parts)
    out.info.threads = std::max(out.info.threads, p.info.threads);
  for (int i : from) out.curves.push_back(parts[size_t(i)].curve);
  return out;
}

}  // namespace paprsek
