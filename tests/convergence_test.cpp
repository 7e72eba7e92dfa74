// Convergence measurement: the session's continueTo (the same samples as one long render, time
// stopped in between), the doubling schedule of measureConvergence, configuration parsing,
// and the CSV / markdown / gnuplot outputs.
#include <gtest/gtest.h>

#include "metrics/convergence.h"
#include "session/convergence_run.h"
#include "test_util.h"

namespace paprsek {
namespace {

std::shared_ptr<const Scene> cornell() { return test::loadAsset("assets/scenes/cornell-box.json"); }

RenderSettings small(int spp) {
  RenderSettings s;
  s.width = 40;
  s.height = 32;
  s.spp = spp;
  return s;
}

TEST(RenderSession, ContinueToAddsExactlyTheSamplesOfALongerRender) {
  const auto scene = cornell();
  RenderSession session(scene, small(3), scene->camera());
  session.start();
  session.wait();
  EXPECT_EQ(session.stats().spp, 3);
  const double paused = session.stats().seconds;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(session.stats().seconds, paused) << "the clock must not run while finished";
  EXPECT_FALSE(session.continueTo(2)) << "not a raise";
  ASSERT_TRUE(session.continueTo(7));
  session.wait();
  const SessionStats st = session.stats();
  session.stop();
  EXPECT_EQ(st.spp, 7);
  const FilmSnapshot a = session.snapshot();
  const FilmSnapshot b = test::render(scene, small(7));
  for (size_t i = 0; i < a.mean.size(); ++i) {
    ASSERT_EQ(a.spp[i], b.spp[i]);
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(a.mean[i][c], b.mean[i][c], 1e-6f * std::max(1.f, b.mean[i][c]));
  }
}

TEST(RenderSession, FirstSampleOffsetsTheSampleIndices) {
  // Samples [2, 4) are the second half of a render of [0, 4): the two halves average to it.
  const auto scene = cornell();
  RenderSettings s = small(2);
  const FilmSnapshot a = test::render(scene, s);
  s.firstSample = 2;
  const FilmSnapshot b = test::render(scene, s);
  const FilmSnapshot whole = test::render(scene, small(4));
  size_t differ = 0;
  for (size_t i = 0; i < a.mean.size(); ++i) {
    ASSERT_EQ(b.spp[i], 2u);
    differ += a.mean[i] != b.mean[i];
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(0.5f * (a.mean[i][c] + b.mean[i][c]), whole.mean[i][c],
                  1e-6f * std::max(1.f, whole.mean[i][c]));
  }
  EXPECT_GT(differ, a.mean.size() / 2) << "the offset render drew new samples";
}

TEST(RenderSession, OffsetAndContinuedRendersDoNotDependOnThreadCount) {
  const auto scene = cornell();
  const auto run = [&](int threads) {
    RenderSettings s = small(2);
    s.firstSample = 5;
    s.threads = threads;
    RenderSession session(scene, s, scene->camera());
    session.start();
    session.wait();
    session.continueTo(5);
    session.wait();
    session.stop();
    return session.snapshot();
  };
  const FilmSnapshot one = run(1), two = run(2);
  for (size_t i = 0; i < one.mean.size(); ++i) {
    ASSERT_EQ(one.mean[i], two.mean[i]) << "pixel " << i;
    ASSERT_EQ(one.variance[i], two.variance[i]) << "pixel " << i;
  }
}

TEST(Convergence, MeasuresAtDoublingSppAndStopsAtTheCap) {
  const auto scene = cornell();
  const FilmSnapshot ref = test::render(scene, small(64));
  RenderSettings s = small(0);
  s.seed = 1;
  s.timeLimit = 600;  // the cap ends it first
  int calls = 0;
  const ConvergenceCurve c = measureConvergence(scene, s, scene->camera(), ref.mean, 16,
                                                [&](const ConvergencePoint&) { ++calls; });
  ASSERT_EQ(c.points.size(), 5u);
  EXPECT_EQ(calls, 5);
  for (size_t i = 0; i < c.points.size(); ++i) {
    EXPECT_EQ(c.points[i].spp, 1 << i);
    if (i) {
      EXPECT_GE(c.points[i].seconds, c.points[i - 1].seconds);
    }
    EXPECT_GT(c.points[i].error.relMse, 0);
  }
  // An unbiased estimator's MSE falls like 1/spp (plus the reference's noise): from 1 to
  // 16 spp it must drop by a large factor.
  EXPECT_LT(c.points[4].error.mse, 0.25 * c.points[0].error.mse);
}

// measureConvergence starts its session at 1 spp and doubles: zsobol must still be laid out for
// the curve's final count (a layout for one sample would give every sample fresh scrambles, an
// error near independent samples', ~10x sobol's with direct light only).
TEST(Convergence, ZSobolIsLaidOutForTheCurvesFinalCount) {
  const auto scene = cornell();
  RenderSettings r = small(1024);
  r.sampler = SamplerType::Sobol;
  r.maxDepth = 1;
  r.seed = 77;
  const FilmSnapshot ref = test::render(scene, r);
  double finalMse[2];
  for (const SamplerType t : {SamplerType::Sobol, SamplerType::ZSobol}) {
    RenderSettings s = small(0);
    s.sampler = t;
    s.maxDepth = 1;
    s.seed = 3;
    s.timeLimit = 600;  // the cap ends it first
    const ConvergenceCurve c = measureConvergence(scene, s, scene->camera(), ref.mean, 64);
    ASSERT_EQ(c.points.back().spp, 64);
    finalMse[t == SamplerType::ZSobol] = c.points.back().error.mse;
  }
  EXPECT_LT(finalMse[1], 2.0 * finalMse[0]) << "zsobol " << finalMse[1] << ", sobol " << finalMse[0];
}

TEST(Convergence, StopsWhenTheTimeRunsOut) {
  const auto scene = cornell();
  const FilmSnapshot ref = test::render(scene, small(4));
  RenderSettings s = small(0);
  s.seed = 1;
  s.timeLimit = 0.05;
  const ConvergenceCurve c = measureConvergence(scene, s, scene->camera(), ref.mean);
  ASSERT_FALSE(c.points.empty());
  const ConvergencePoint& last = c.points.back();
  EXPECT_GE(last.seconds, 0.05);
  // Rendering stops at the first pass boundary after the limit; passes are at most 4 spp.
  if (c.points.size() > 1) {
    EXPECT_LE(last.spp, 2 * c.points[c.points.size() - 2].spp);
  }
}

TEST(Convergence, ParsesConfigurations) {
  std::vector<SettingField> f;
  EXPECT_EQ(parseConfig("direct=mis  survival=rr-albedo", f), "");
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[1].key, "survival");
  EXPECT_EQ(f[1].value, "rr-albedo");
  EXPECT_NE(parseConfig("direct", f).find("not key=value"), std::string::npos);
  EXPECT_NE(parseConfig("direct=best", f).find("direct: 'best' is not one of"), std::string::npos);
  EXPECT_NE(parseConfig("colour=red", f).find("unknown setting"), std::string::npos);
  EXPECT_NE(parseConfig("   ", f).find("empty"), std::string::npos);
}

std::vector<ConvergenceCurve> twoCurves() {
  ConvergenceCurve a, b;
  a.label = "direct=mis";
  b.label = "direct=bsdf, \"quoted\"";
  for (int i = 0; i < 3; ++i) {
    ConvergencePoint p;
    p.seconds = 0.5 * (1 << i);
    p.spp = 1 << i;
    p.error.relMse = 0.1 / (1 << i);
    p.error.mse = 0.01 / (1 << i);
    a.points.push_back(p);
    p.error.relMse *= 4;  // four times the error at the same time: a quarter of the efficiency
    b.points.push_back(p);
  }
  return {b, a};
}

TEST(Convergence, EfficiencyTableRanksAndRatios) {
  const auto curves = twoCurves();
  EXPECT_DOUBLE_EQ(efficiency(curves[1].points.back()), 1.0 / (0.025 * 2.0));
  ConvergenceInfo info;
  info.scene = "cornell-box";
  info.reference = "ref.exr";
  info.referenceSpp = "4096";
  info.timeBudget = 2;
  info.threads = 2;
  const std::string md = efficiencyMarkdown(curves, info);
  const size_t mis = md.find("| `direct=mis` |"), bsdf = md.find("| `direct=bsdf");
  ASSERT_NE(mis, std::string::npos) << md;
  ASSERT_NE(bsdf, std::string::npos) << md;
  EXPECT_LT(mis, bsdf) << "best first";
  EXPECT_NE(md.find("| 0.1 | 20 | 1.000 |"), std::string::npos) << md;  // 0.025 x 4 spp
  EXPECT_NE(md.find("| 0.4 | 5 | 0.250 |"), std::string::npos) << md;
  EXPECT_NE(md.find("4096 spp"), std::string::npos);
}

TEST(Convergence, CsvHasEveryPointAndQuotesLabels) {
  const std::string csv = convergenceCsv(twoCurves());
  EXPECT_EQ(
      csv.rfind("config,seconds,spp,mse,relmse,relae,ae,nonfinite_pixels,invalid_samples\n", 0),
      0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);
  EXPECT_NE(csv.find("\"direct=bsdf, \"\"quoted\"\"\",2,4,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("direct=mis,0.5,1,0.01,0.1,"), std::string::npos) << csv;
}

TEST(Convergence, GnuplotScriptPlotsEveryCurve) {
  ConvergenceInfo info;
  info.scene = "s";
  info.threads = 2;
  info.referenceNoiseRelMse = 1e-5;
  const std::string gp = gnuplotScript(twoCurves(), info, "out/plot.png");
  EXPECT_NE(gp.find("set output \"out/plot.png\""), std::string::npos);
  EXPECT_NE(gp.find("set logscale xy"), std::string::npos);
  EXPECT_NE(gp.find("$c0 using 1:2"), std::string::npos);
  EXPECT_NE(gp.find("$c1 using 1:2"), std::string::npos);
  EXPECT_NE(gp.find("title \"direct=bsdf, \\\"quoted\\\"\""), std::string::npos) << gp;
  EXPECT_NE(gp.find("1e-05 with lines"), std::string::npos) << gp;
  EXPECT_NE(gp.find("2 0.025\n"), std::string::npos) << gp;
}

}  // namespace
}  // namespace paprsek
