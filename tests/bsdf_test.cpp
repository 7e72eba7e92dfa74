// BSDFs: the GGX of the Veach scene (D, separable Smith G1, no Fresnel), Lambert and mirror.
// Chi-square tests of sampling against pdf() at the roughnesses and incident angles up
// to 85 degrees, pdf integrals, and the consistency of sample(), eval() and pdf().
#include <gtest/gtest.h>

#include "core/rng.h"
#include "materials/bsdf.h"
#include "materials/ggx.h"
#include "stats.h"

namespace paprsek {
namespace {

constexpr double kAlpha = 1e-3;

MaterialDesc ggxMaterial(float alpha) {
  MaterialDesc m;
  m.type = MaterialType::Ggx;
  m.specular = vec3(1.f);
  m.alpha = alpha;
  return m;
}

// Independent double-precision GGX D for the test's own Jacobians.
double ggxD(const glm::dvec3& h, double a) {
  const double a2 = a * a, d = a2 * h.z * h.z + h.x * h.x + h.y * h.y;
  return a2 / (M_PI * d * d);
}

// The binning map: (v, b) in [0,1)^2 -> microfacet normal h. With u = 1 - (1-v)^2,
// tan^2(theta_h) = a^2 u / (1-u) and phi = 2 pi b, uniform (u, b) gives h the density
// D(h) cos(theta_h), so d(omega_h) = 2 (1-v) dv db / (D(h) cos theta_h) and
// d(omega_i) = 4 |wo.h| d(omega_h). The v coordinate removes the 1/sqrt(1-u) singularity of
// the long GGX tail from the quadrature.
glm::dvec3 mapToHalfVector(double v, double b, double a) {
  const double omu = (1 - v) * (1 - v), u = 1 - omu;
  const double t2 = a * a * u / omu;
  const double c = 1 / std::sqrt(1 + t2), s = std::sqrt(t2) * c, phi = 2 * M_PI * b;
  return {s * std::cos(phi), s * std::sin(phi), c};
}
double mapJacobian(double v, const glm::dvec3& h, double a) {
  return 2 * (1 - v) / (ggxD(h, a) * h.z);  // d(omega_h) / (dv db)
}
void halfVectorToMap(const glm::dvec3& h, double a, double& v, double& b) {
  const double t = (h.x * h.x + h.y * h.y) / (h.z * h.z * a * a);
  v = 1 - std::sqrt(1 / (1 + t));  // 1 - sqrt(1 - u), u = t / (1 + t)
  b = std::atan2(h.y, h.x) / (2 * M_PI);
  if (b < 0) b += 1;
}

struct GgxCase {
  float alpha, thetaDeg;
};

class GgxSampling : public ::testing::TestWithParam<GgxCase> {};

TEST_P(GgxSampling, ChiSquareAgainstPdf) {
  const GgxCase c = GetParam();
  const MaterialDesc m = ggxMaterial(c.alpha);
  const Bsdf bsdf(m);
  const double th = glm::radians(double(c.thetaDeg));
  const vec3 wo(float(std::sin(th)), 0.f, float(std::cos(th)));
  const glm::dvec3 wod(wo);
  constexpr int kU = 16, kB = 32, kN = 1000000, kSub = 12;  // cells, samples, nodes per side
  // Cells: kU x kB in (u, b), plus one for samples the sampler rejects (wi below the horizon).
  std::vector<double> obs(kU * kB + 1, 0.0), exp(obs.size(), 0.0);
  Pcg32 rng(uint64_t(c.alpha * 1e6), uint64_t(c.thetaDeg));
  int maxPdfMismatch = 0;
  for (int i = 0; i < kN; ++i) {
    const auto s = bsdf.sample(wo, rng.next2D());
    if (!s) {
      obs.back() += 1;
      continue;
    }
    // Consistency at the sample: pdf and weight agree with pdf() and eval().
    const float p = bsdf.pdf(wo, s->wi);
    const vec3 f = bsdf.eval(wo, s->wi);
    if (std::abs(p - s->pdf) > 2e-3f * s->pdf) ++maxPdfMismatch;
    if (i < 2000) {
      EXPECT_NEAR(s->weight.x, f.x * s->wi.z / s->pdf, 2e-3f * s->weight.x + 1e-6f);
      EXPECT_FALSE(s->delta);
    }
    const glm::dvec3 h = glm::normalize(glm::dvec3(s->wi) + wod);
    double u, b;
    halfVectorToMap(h, c.alpha, u, b);
    obs[size_t(std::min(kU - 1, int(u * kU))) * kB + std::min(kB - 1, int(b * kB))] += 1;
  }
  EXPECT_EQ(maxPdfMismatch, 0) << "sampled pdf differs from pdf()";
  // Midpoint quadrature of pdf() over each cell; a cell that the horizon cuts so that no node
  // is valid is integrated again on a finer grid.
  const auto cellIntegral = [&](int iu, int ib, int sub) {
    double sum = 0;
    for (int a = 0; a < sub; ++a)
      for (int k = 0; k < sub; ++k) {
        const double u = (iu + (a + 0.5) / sub) / kU, b = (ib + (k + 0.5) / sub) / kB;
        const glm::dvec3 h = mapToHalfVector(u, b, c.alpha);
        const double woh = glm::dot(wod, h);
        if (woh <= 0) continue;
        const glm::dvec3 wi = 2 * woh * h - wod;
        if (wi.z <= 0) continue;
        const double jac = 4 * woh * mapJacobian(u, h, c.alpha);
        sum += double(bsdf.pdf(wo, glm::normalize(vec3(wi)))) * jac;
      }
    return sum / (double(sub) * sub) / (kU * kB);
  };
  double inside = 0;
  for (int iu = 0; iu < kU; ++iu)
    for (int ib = 0; ib < kB; ++ib) {
      double e = cellIntegral(iu, ib, kSub);
      if (e == 0) e = cellIntegral(iu, ib, 8 * kSub);
      exp[size_t(iu) * kB + ib] = kN * e;
      inside += e;
    }
  // The pdf over the upper hemisphere plus the rejected mass is one.
  exp.back() = kN * std::max(0.0, 1.0 - inside);
  EXPECT_LE(inside, 1.0 + 1e-3);
  const auto r = test::chiSquareTest(obs, exp);
  EXPECT_GT(r.pValue, test::sidak(kAlpha, 20))
      << "alpha " << c.alpha << " theta " << c.thetaDeg << "\n"
      << r.report;
}

INSTANTIATE_TEST_SUITE_P(Roughness, GgxSampling,
                         ::testing::Values(GgxCase{0.0025f, 0}, GgxCase{0.0025f, 45},
                                           GgxCase{0.0025f, 85}, GgxCase{0.01f, 0},
                                           GgxCase{0.01f, 30}, GgxCase{0.01f, 70},
                                           GgxCase{0.01f, 85}, GgxCase{0.09f, 10},
                                           GgxCase{0.09f, 45}, GgxCase{0.09f, 80},
                                           GgxCase{0.09f, 85}, GgxCase{0.5f, 0}, GgxCase{0.5f, 30},
                                           GgxCase{0.5f, 60}, GgxCase{0.5f, 85}),
                         [](const auto& info) {
                           return "a" + std::to_string(int(info.param.alpha * 10000)) + "_t" +
                                  std::to_string(int(info.param.thetaDeg));
                         });

// D is a normalised distribution of normals: the integral of D(h) cos(theta_h) is 1. The
// quadrature uses theta = atan(a tan(pi s / 2)), which concentrates nodes where D lives without
// relying on D's own sampling formula.
TEST(Ggx, DistributionIsNormalised) {
  for (const double a : {1e-4, 0.0025, 0.01, 0.09, 0.5, 1.0}) {
    constexpr int kN = 200000;
    double sum = 0;
    for (int i = 0; i < kN; ++i) {
      const double s = (i + 0.5) / kN;
      const double th = std::atan(a * std::tan(M_PI * s / 2));
      const double dth = a * (M_PI / 2) / (std::cos(M_PI * s / 2) * std::cos(M_PI * s / 2)) /
                         (1 + a * a * std::tan(M_PI * s / 2) * std::tan(M_PI * s / 2));
      const vec3 h(float(std::sin(th)), 0.f, float(std::cos(th)));
      sum += ggx::D(h, float(a)) * std::cos(th) * std::sin(th) * 2 * M_PI * dth / kN;
    }
    EXPECT_NEAR(sum, 1.0, 2e-3) << "alpha " << a;
  }
}

// Smith G1 normalises the visible normals: integral of G1(wo) max(0, wo.h) D(h) / wo.z = 1.
TEST(Ggx, VisibleNormalsAreNormalised) {
  for (const double a : {0.01, 0.09, 0.5})
    for (const double thDeg : {0.0, 45.0, 85.0}) {
      const double th = glm::radians(thDeg);
      const glm::dvec3 wo(std::sin(th), 0, std::cos(th));
      constexpr int kN = 600;
      double sum = 0;
      for (int i = 0; i < kN; ++i)
        for (int j = 0; j < kN; ++j) {
          const double v = (i + 0.5) / kN;
          const glm::dvec3 h = mapToHalfVector(v, (j + 0.5) / kN, a);
          sum += ggxD(h, a) * std::max(0.0, glm::dot(wo, h)) / wo.z * mapJacobian(v, h, a) /
                 (double(kN) * kN);
        }
      sum *= ggx::G1(vec3(wo), float(a));
      EXPECT_NEAR(sum, 1.0, 3e-3) << "alpha " << a << " theta " << thDeg;
    }
}

TEST(Ggx, MatchesTheSceneDefinition) {
  // f = C D(h) G1(wi) G1(wo) / (4 |n.wi| |n.wo|), G1 = 2 / (1 + sqrt(1 + a^2 tan^2)).
  const float a = 0.09f;
  MaterialDesc m = ggxMaterial(a);
  m.specular = vec3(0.5f);
  const Bsdf bsdf(m);
  const vec3 wo = glm::normalize(vec3(0.3f, -0.2f, 0.8f)),
             wi = glm::normalize(vec3(-0.4f, 0.1f, 0.6f));
  const glm::dvec3 h = glm::normalize(glm::dvec3(wo) + glm::dvec3(wi));
  const auto g1 = [&](glm::dvec3 w) {
    const double t2 = (w.x * w.x + w.y * w.y) / (w.z * w.z);
    return 2 / (1 + std::sqrt(1 + double(a) * a * t2));
  };
  const double expected = 0.5 * ggxD(h, a) * g1(wi) * g1(wo) / (4 * wi.z * wo.z);
  EXPECT_NEAR(bsdf.eval(wo, wi).x, expected, 1e-5 * expected);
  EXPECT_EQ(bsdf.eval(wo, vec3(wi.x, wi.y, -wi.z)), vec3(0.f));  // reflection only
}

// Energy: with C = 1, the directional albedo is E[G1(wi)] <= 1, and the rr-albedo table agrees
// with a direct Monte Carlo estimate.
TEST(Ggx, AlbedoTableMatchesMonteCarlo) {
  Pcg32 rng(77, 1);
  for (const float a : {0.0025f, 0.09f, 0.5f, 1.f})
    for (const float c : {0.05f, 0.5f, 1.f}) {
      const MaterialDesc m = ggxMaterial(a);
      const Bsdf bsdf(m);
      const vec3 wo(std::sqrt(1 - c * c), 0.f, c);
      test::RunningStats st;
      for (int i = 0; i < 20000; ++i) {
        const auto s = bsdf.sample(wo, rng.next2D());
        st.add(s ? s->weight.x : 0.0);
      }
      EXPECT_LE(st.mean, 1.0 + 5 * st.standardError());
      EXPECT_NEAR(bsdf.albedo(wo).x, st.mean, 5 * st.standardError() + 0.02)
          << "alpha " << a << " cos " << c;
    }
}

// Hard cases: alpha 1e-4 and grazing 89.9 degrees give finite, positive samples and pdfs.
TEST(Ggx, ExtremeRoughnessAndGrazingAreFinite) {
  Pcg32 rng(3, 3);
  for (const float a : {1e-4f, 0.0025f, 1.f})
    for (const double thDeg : {0.0, 60.0, 89.9}) {
      const MaterialDesc m = ggxMaterial(a);
      const Bsdf bsdf(m);
      const double th = glm::radians(thDeg);
      const vec3 wo(float(std::sin(th)), 0.f, float(std::cos(th)));
      int accepted = 0;
      for (int i = 0; i < 10000; ++i) {
        const auto s = bsdf.sample(wo, rng.next2D());
        if (!s) continue;
        ++accepted;
        ASSERT_TRUE(std::isfinite(s->pdf) && s->pdf > 0) << a << " " << thDeg;
        ASSERT_TRUE(isFinite(s->weight)) << a << " " << thDeg;
        ASSERT_LE(s->weight.x, 1.f + 1e-4f);
        ASSERT_TRUE(isFinite(bsdf.eval(wo, s->wi)));
      }
      EXPECT_GT(accepted, 1000) << a << " " << thDeg;
    }
}

TEST(Lambert, SamplingWeightIsAlbedoAndPdfIsCosine) {
  MaterialDesc m;
  m.albedo = vec3(0.2f, 0.5f, 0.8f);
  const Bsdf bsdf(m);
  Pcg32 rng(1, 1);
  const vec3 wo = glm::normalize(vec3(0.1f, 0.2f, 0.9f));
  for (int i = 0; i < 1000; ++i) {
    const auto s = bsdf.sample(wo, rng.next2D());
    ASSERT_TRUE(s);
    EXPECT_NEAR(s->pdf, s->wi.z / kPi, 1e-6f);
    EXPECT_NEAR(bsdf.pdf(wo, s->wi), s->pdf, 1e-6f);
    EXPECT_EQ(s->weight, m.albedo);
    const vec3 f = bsdf.eval(wo, s->wi);
    EXPECT_NEAR(f.y * s->wi.z / s->pdf, m.albedo.y, 1e-5f);
  }
  EXPECT_EQ(bsdf.albedo(wo), m.albedo);
  EXPECT_FALSE(bsdf.isGlossy());
}

TEST(Mirror, IsADeltaLobe) {
  MaterialDesc m;
  m.type = MaterialType::Mirror;
  m.specular = vec3(0.9f);
  const Bsdf bsdf(m);
  const vec3 wo = glm::normalize(vec3(0.3f, -0.4f, 0.5f));
  const auto s = bsdf.sample(wo, vec2(0.3f, 0.7f));
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->delta);
  EXPECT_NEAR(s->wi.x, -wo.x, 1e-7f);
  EXPECT_NEAR(s->wi.z, wo.z, 1e-7f);
  EXPECT_EQ(s->weight, m.specular);
  EXPECT_EQ(bsdf.eval(wo, s->wi), vec3(0.f));  // no density: never MIS-weighted
  EXPECT_EQ(bsdf.pdf(wo, s->wi), 0.f);
  EXPECT_TRUE(bsdf.isDelta());
}

}  // namespace
}  // namespace paprsek
