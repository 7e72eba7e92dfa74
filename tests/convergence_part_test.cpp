// The parts of a sweep spread over jobs (`converge --only I`, `converge --combine`): a part
// round-trips exactly, the combined outputs equal the one-machine outputs of the same curves,
// and parts that do not make one sweep are refused with the file and the problem named.
#include <gtest/gtest.h>

#include "metrics/convergence_part.h"

namespace paprsek {
namespace {

const std::vector<std::string> kConfigs = {"direct=mis", "direct=bsdf", "direct=light lights=all"};

ConvergenceInfo sweepInfo() {
  ConvergenceInfo info;
  info.scene = "cornell-box";
  info.reference = "ref.exr";
  info.referenceSpp = "64";
  info.sppBudget = 8;
  info.threads = 2;
  info.referenceNoiseRelMse = 1.0 / 3.0;  // not exact in decimal
  info.referenceNoiseBasis = "per-pixel variance";
  return info;
}

ConvergencePart part(int index) {
  ConvergencePart p{index, kConfigs, sweepInfo(), {}};
  p.curve.label = kConfigs[size_t(index)];
  parseConfig(p.curve.label, p.curve.config);
  for (int spp = 1; spp <= 8; spp *= 2) {
    ConvergencePoint q;
    q.spp = spp;
    q.seconds = 0.1 * spp + 1e-9 * index;
    q.error.mse = 0.1 / (spp * (index + 1)) / 7.0;
    q.error.relMse = 3.0 * q.error.mse;
    q.error.relAe = std::sqrt(q.error.relMse);
    q.error.ae = q.error.mse * 0.9;
    q.error.pixels = 1280;
    q.error.nonFinite = uint64_t(index);
    q.invalidSamples = 2u * uint64_t(index);
    p.curve.points.push_back(q);
  }
  return p;
}

TEST(ConvergencePart, RoundTripsEveryFieldExactly) {
  const ConvergencePart a = part(1);
  const ConvergencePart b = parseConvergencePart(convergencePartJson(a), "p.json");
  EXPECT_EQ(b.index, 1);
  EXPECT_EQ(b.configs, kConfigs);
  EXPECT_EQ(b.curve.label, "direct=bsdf");
  ASSERT_EQ(b.curve.config.size(), 1u);
  EXPECT_EQ(b.curve.config[0].value, "bsdf");
  EXPECT_EQ(b.info.scene, "cornell-box");
  EXPECT_EQ(b.info.sppBudget, 8);
  EXPECT_EQ(b.info.referenceNoiseRelMse, a.info.referenceNoiseRelMse);
  EXPECT_EQ(b.info.referenceNoiseBasis, "per-pixel variance");
  ASSERT_EQ(b.curve.points.size(), a.curve.points.size());
  for (size_t i = 0; i < a.curve.points.size(); ++i) {
    const ConvergencePoint &x = a.curve.points[i], &y = b.curve.points[i];
    EXPECT_EQ(x.seconds, y.seconds);  // bit for bit, not to 6 digits
    EXPECT_EQ(x.spp, y.spp);
    EXPECT_EQ(x.error.mse, y.error.mse);
    EXPECT_EQ(x.error.relMse, y.error.relMse);
    EXPECT_EQ(x.error.relAe, y.error.relAe);
    EXPECT_EQ(x.error.ae, y.error.ae);
    EXPECT_EQ(x.error.pixels, y.error.pixels);
    EXPECT_EQ(x.error.nonFinite, y.error.nonFinite);
    EXPECT_EQ(x.invalidSamples, y.invalidSamples);
  }
  ConvergencePart none = a;
  none.info.referenceNoiseRelMse.reset();
  EXPECT_FALSE(parseConvergencePart(convergencePartJson(none), "p").info.referenceNoiseRelMse);
}

TEST(ConvergencePart, CombinedInAnyOrderGivesTheOneMachineOutputs) {
  std::vector<ConvergencePart> parts;
  std::vector<ConvergenceCurve> curves;
  for (int i = 0; i < 3; ++i) curves.push_back(part(i).curve);
  for (int i : {2, 0, 1})
    parts.push_back(parseConvergencePart(convergencePartJson(part(i)), "p" + std::to_string(i)));
  const CombinedConvergence all = combineConvergenceParts(parts, {"p2", "p0", "p1"});
  ConvergenceInfo info = sweepInfo();
  EXPECT_EQ(convergenceCsv(all.curves), convergenceCsv(curves));
  EXPECT_EQ(efficiencyMarkdown(all.curves, all.info), efficiencyMarkdown(curves, info));
  EXPECT_EQ(gnuplotScript(all.curves, all.info, "x.png"), gnuplotScript(curves, info, "x.png"));
  EXPECT_NE(efficiencyMarkdown(curves, info).find("8 spp per configuration"), std::string::npos)
      << efficiencyMarkdown(curves, info);
}

std::string combineError(std::vector<ConvergencePart> parts) {
  std::vector<std::string> names;
  for (size_t i = 0; i < parts.size(); ++i) names.push_back("part" + std::to_string(i));
  try {
    combineConvergenceParts(parts, names);
  } catch (const ConvergencePartError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ConvergencePart, RefusesIncompleteDuplicatedAndForeignParts) {
  EXPECT_EQ(combineError({part(0), part(2)}),
            "incomplete: no part for configuration(s) 1 ('direct=bsdf') of 3");
  EXPECT_EQ(combineError({part(0), part(1), part(1), part(2)}),
            "configuration 1 ('direct=bsdf') is in both part1 and part2");
  ConvergencePart other = part(1);
  other.info.sppBudget = 16;
  EXPECT_EQ(combineError({part(0), other, part(2)}),
            "parts of different sweeps: the budget is different in part0 and part1");
  other = part(2);
  other.configs.pop_back();
  other.index = 1;
  EXPECT_NE(combineError({part(0), part(1), other}).find("the list of configurations"),
            std::string::npos);
  other = part(2);
  other.info.scene = "veach-mis";
  EXPECT_NE(combineError({part(0), part(1), other})
                .find("the scene is different in part0 and "
                      "part2"),
            std::string::npos);
}

std::string parseError(const std::string& text) {
  try {
    parseConvergencePart(text, "t.json");
  } catch (const ConvergencePartError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ConvergencePart, BadFilesNameTheFieldAndTheProblem) {
  EXPECT_EQ(parseError("{\"format\": "), "t.json: not JSON (byte 12)");
  EXPECT_NE(parseError("{\"format\": \"x\"}").find("t.json: field 'format' is not"),
            std::string::npos);
  std::string good = convergencePartJson(part(0));
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? t : t.replace(at, from.size(), to);
  };
  EXPECT_EQ(parseError(with("\"index\": 0", "\"index\": 3")),
            "t.json: field 'index' is 3 but there are 3 configurations");
  EXPECT_EQ(parseError(with("\"index\": 0", "\"index\": \"a\"")),
            "t.json: field 'index' has the wrong type (string)");
  EXPECT_EQ(parseError(with("\"spp_budget\": 8,", "")),
            "t.json: info: field 'spp_budget' is missing");
  EXPECT_EQ(parseError(with("\"relmse\"", "\"relMSE\"")),
            "t.json: points[0]: field 'relmse' is missing");
  EXPECT_EQ(parseError(with("\"direct=mis\"", "\"direct=fast\""))
                .rfind("t.json: configuration "
                       "'direct=fast': direct:",
                       0),
            0u);
}

}  // namespace
}  // namespace paprsek
