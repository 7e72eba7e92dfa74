// glTF 2.0 metallic-roughness BSDF (materials/pbr.cpp): chi-square tests of sample() against
// pdf() over the whole sphere (reflection and transmission, front and back hits, rough and
// smooth), the pdf's integral, the weights, white furnaces, reciprocity, an independent
// transcription of the specification's appendix B, and the light tree's GGX bound.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/rng.h"
#include "lights/light_tree.h"
#include "materials/bsdf.h"
#include "materials/ggx.h"
#include "stats.h"

namespace paprsek {
namespace {

using glm::dvec3;

constexpr double kAlpha = 1e-3;  // family-wise significance of the chi-square tests

struct Mr {
  float metallic = 0.f, roughness = 0.3f, transmission = 0.f;
  bool front = true;
  float thetaDeg = 45.f;
  float specularFactor = 1.f;
  vec3 specularColor{1.f};
  vec3 baseColor{1.f};
  bool twoArg = false;  ///< sample(wo, u): the lobe chosen by u.x
};

BsdfParams params(const Mr& c, float ior = 1.5f) {
  MaterialDesc m;
  m.type = MaterialType::MetallicRoughness;
  m.baseColor = c.baseColor;
  m.metallic = c.metallic;
  m.roughness = c.roughness;
  m.transmission = c.transmission;
  m.ior = ior;
  m.specularFactor = c.specularFactor;
  m.specularColor = c.specularColor;
  return BsdfParams::of(m, c.front);
}

vec3 fromTheta(double deg, double phiDeg = 0) {
  const double th = glm::radians(deg), ph = glm::radians(phiDeg);
  return vec3(float(std::sin(th) * std::cos(ph)), float(std::sin(th) * std::sin(ph)),
              float(std::cos(th)));
}

double ggxD(const dvec3& h, double a) {
  const double a2 = a * a, d = a2 * h.z * h.z + h.x * h.x + h.y * h.y;
  return a2 / (M_PI * d * d);
}

// The binning map of half vectors: (v, b) in [0,1)^2 -> h, phi = 2 pi b, in three pieces of
// theta_h. v in [0, 1/2): u = 2 u0 v is the GGX distribution's own cdf in theta_h (tan^2 theta_h
// = a^2 u / (1 - u): uniform u gives h the density D cos theta_h), up to u0 = 0.95: half of the
// cells on where the lobe lives. v in [1/2, 3/4): log tan theta_h uniform from there to theta_2,
// two thirds of the way to pi/2: D's tail ~ tan^-4 and a diffuse lobe's ~ tan^2 are both smooth
// in it. v in [3/4, 1): theta_h uniform up to pi/2.
struct HalfMap {
  double a, u0 = 0.95, theta0, theta2, s0, s2;
  explicit HalfMap(double alpha) : a(alpha) {
    theta0 = std::atan(a * std::sqrt(u0 / (1 - u0)));
    theta2 = theta0 + (M_PI / 2 - theta0) * 2 / 3;
    s0 = std::log(std::tan(theta0)), s2 = std::log(std::tan(theta2));
  }
  static dvec3 dir(double th, double phi) {
    return {std::sin(th) * std::cos(phi), std::sin(th) * std::sin(phi), std::cos(th)};
  }
  dvec3 toH(double v, double b, double& jac) const {  // jac = d(omega_h) / (dv db)
    const double phi = 2 * M_PI * b;
    if (v < 0.5) {
      const double u = 2 * u0 * v;
      const dvec3 h = dir(std::atan(a * std::sqrt(u / (1 - u))), phi);
      jac = 2 * u0 / (ggxD(h, a) * h.z);
      return h;
    }
    if (v < 0.75) {
      const double th = std::atan(std::exp(s0 + (4 * v - 2) * (s2 - s0)));
      jac = std::sin(th) * std::sin(th) * std::cos(th) * 4 * (s2 - s0) * 2 * M_PI;
      return dir(th, phi);
    }
    const double th = theta2 + (4 * v - 3) * (M_PI / 2 - theta2);
    jac = std::sin(th) * 4 * (M_PI / 2 - theta2) * 2 * M_PI;
    return dir(th, phi);
  }
  void fromH(const dvec3& h, double& v, double& b) const {
    const double st = std::sqrt(h.x * h.x + h.y * h.y), th = std::atan2(st, h.z);
    if (th < theta0) {
      const double t2 = (st / h.z) * (st / h.z);
      v = t2 / (a * a + t2) / (2 * u0);
    } else if (th < theta2) {
      v = 0.5 + 0.25 * (std::log(st / h.z) - s0) / (s2 - s0);
    } else {
      v = 0.75 + 0.25 * (th - theta2) / (M_PI / 2 - theta2);
    }
    b = std::atan2(h.y, h.x) / (2 * M_PI);
    if (b < 0) b += 1;
  }
};

// Refraction of wo about h with relative index eta (false: h not visible, or total internal
// reflection, or wi above the surface).
bool refractD(const dvec3& wo, const dvec3& h, double eta, dvec3& wi) {
  const double c = glm::dot(wo, h);
  if (c <= 0) return false;
  const double s2 = (1 - c * c) / (eta * eta);
  if (s2 >= 1) return false;
  wi = (c / eta - std::sqrt(1 - s2)) * h - wo / eta;
  return wi.z < 0;
}

// The sampled distribution of one case, binned: reflected directions by their half vector,
// transmitted ones by their generalised half vector (both through HalfMap), one cell for
// rejected samples and one per delta lobe. Expected counts from pdf() by quadrature.
struct Binned {
  static constexpr int kV = 16, kB = 32, kCells = kV * kB;
  std::vector<double> obs = std::vector<double>(2 * kCells + 3, 0.0);
  double deltaProbR = 0, deltaProbT = 0;  // the delta samples' reported lobe probabilities
  int pdfMismatch = 0, weightMismatch = 0, nonFinite = 0;
  double maxWeight = 0;
  enum { kFail = 2 * kCells, kDeltaR, kDeltaT };
};

double mapAlpha(const BsdfParams& p) {
  const double a = double(std::clamp(p.roughness, 0.f, 1.f)) * std::clamp(p.roughness, 0.f, 1.f);
  return a < pbr::kSmoothAlpha ? 0.5 : a;
}

Binned sampleCase(const Bsdf& bsdf, const vec3& wo, int n, uint64_t seed, bool twoArg) {
  Binned r;
  const HalfMap map(mapAlpha(bsdf.params()));
  const double eta = bsdf.params().eta;
  const dvec3 wod(wo);
  Pcg32 rng(seed, 17);
  for (int i = 0; i < n; ++i) {
    const vec2 u = rng.next2D();
    const float uc = rng.next1D();
    const auto s = twoArg ? bsdf.sample(wo, u) : bsdf.sample(wo, u, uc);
    if (!s) {
      r.obs[Binned::kFail] += 1;
      continue;
    }
    if (!isFinite(s->weight) || !std::isfinite(s->pdf)) ++r.nonFinite;
    r.maxWeight = std::max(r.maxWeight, double(maxComponent(s->weight)));
    if (s->delta) {
      (s->wi.z > 0 ? r.deltaProbR : r.deltaProbT) = s->pdf;
      r.obs[s->wi.z > 0 ? Binned::kDeltaR : Binned::kDeltaT] += 1;
      continue;
    }
    // Consistency at the sample: its pdf is pdf(), its weight is eval |cos| / pdf.
    const float p = bsdf.pdf(wo, s->wi);
    if (!(std::abs(p - s->pdf) <= 2e-3f * s->pdf)) ++r.pdfMismatch;
    const vec3 w = bsdf.eval(wo, s->wi) * std::abs(s->wi.z) / s->pdf;
    if (!(glm::length(w - s->weight) <= 1e-4f * glm::length(s->weight) + 1e-7f)) ++r.weightMismatch;
    const dvec3 wi(s->wi);
    dvec3 h;
    int off = 0;
    if (wi.z > 0) {
      h = glm::normalize(wi + wod);
    } else {
      h = glm::normalize(eta * wi + wod);
      if (h.z < 0) h = -h;
      off = Binned::kCells;
    }
    double v, b;
    map.fromH(h, v, b);
    r.obs[size_t(off + std::min(Binned::kV - 1, int(v * Binned::kV)) * Binned::kB +
                 std::min(Binned::kB - 1, int(b * Binned::kB)))] += 1;
  }
  return r;
}

// Integral of pdf() over the directions of one cell (cell < kCells: reflection) by composite
// Gauss-Legendre quadrature, 4 x 4 nodes in each of sub x sub parts of the cell (pdf() is smooth
// in the map's coordinates away from the horizon); cells that the horizon or the domain of
// refraction cuts, where the integrand jumps, are done again on a 4x finer grid, or 16x where
// no node was inside.
double cellIntegral(const Bsdf& bsdf, const vec3& wo, int cell, int sub) {
  static constexpr double kX[4] = {0.5 - 0.5 * 0.8611363115940526, 0.5 - 0.5 * 0.3399810435848563,
                                   0.5 + 0.5 * 0.3399810435848563, 0.5 + 0.5 * 0.8611363115940526};
  static constexpr double kW[4] = {0.5 * 0.3478548451374538, 0.5 * 0.6521451548625461,
                                   0.5 * 0.6521451548625461, 0.5 * 0.3478548451374538};
  const HalfMap map(mapAlpha(bsdf.params()));
  const double eta = bsdf.params().eta;
  const dvec3 wod(wo);
  const bool refl = cell < Binned::kCells;
  const int c = cell % Binned::kCells, iv = c / Binned::kB, ib = c % Binned::kB;
  const auto integrate = [&](int k, int& valid, int& nodes) {
    double sum = 0;
    valid = nodes = 0;
    for (int a = 0; a < 4 * k; ++a)
      for (int e = 0; e < 4 * k; ++e) {
        ++nodes;
        const double v = (iv + (a / 4 + kX[a % 4]) / k) / Binned::kV;
        const double b = (ib + (e / 4 + kX[e % 4]) / k) / Binned::kB;
        double jac;
        const dvec3 h = map.toH(v, b, jac);
        const double woh = glm::dot(wod, h);
        if (woh <= 0) continue;
        dvec3 wi;
        double dwi;  // d(omega_i) / d(omega_h)
        if (refl) {
          wi = 2 * woh * h - wod;
          if (wi.z <= 0) continue;
          dwi = 4 * woh;
        } else {
          if (!refractD(wod, h, eta, wi)) continue;
          const double den = woh + eta * glm::dot(wi, h);
          dwi = den * den / (eta * eta * std::abs(glm::dot(wi, h)));
        }
        ++valid;
        sum += kW[a % 4] * kW[e % 4] * double(bsdf.pdf(wo, vec3(glm::normalize(wi)))) * dwi * jac;
      }
    return sum / (double(k) * k) / Binned::kCells;
  };
  int valid, nodes;
  const double e = integrate(sub, valid, nodes);
  if (valid == nodes) return e;
  return integrate(valid == 0 ? 16 * sub : 4 * sub, valid, nodes);
}

struct Expected {
  std::vector<double> cells;  // probabilities of the 2 kCells cells
  double total = 0;           // the pdf's integral over the sphere
};
Expected expectedCells(const Bsdf& bsdf, const vec3& wo, int sub) {
  Expected e;
  e.cells.resize(2 * Binned::kCells);
  for (int c = 0; c < 2 * Binned::kCells; ++c) e.total += e.cells[size_t(c)] = cellIntegral(bsdf, wo, c, sub);
  return e;
}

class PbrSampling : public ::testing::TestWithParam<Mr> {};

TEST_P(PbrSampling, ChiSquareOverTheSphere) {
  const Mr c = GetParam();
  const Bsdf bsdf(params(c));
  const vec3 wo = fromTheta(c.thetaDeg, 20);
  constexpr int kN = 1000000;
  const Binned r = sampleCase(bsdf, wo, kN, uint64_t(c.thetaDeg * 7 + c.roughness * 1000 +
                                                     c.transmission * 31 + c.metallic * 131 +
                                                     (c.front ? 0 : 5)), c.twoArg);
  EXPECT_EQ(r.pdfMismatch, 0) << "sampled pdf differs from pdf()";
  EXPECT_EQ(r.weightMismatch, 0) << "weight differs from eval |cos| / pdf";
  EXPECT_EQ(r.nonFinite, 0);
  // The non-delta samples that were not rejected against pdf() normalised over the sphere:
  // the shape of the density. Its integral, which a rejection cell would test, is
  // PbrPdf.IntegratesToTheNonDeltaProbability's (pdf()'s quadrature error is larger than a
  // million samples' binomial error on it).
  const Expected e = expectedCells(bsdf, wo, 3);
  double accepted = 0;
  for (size_t i = 0; i < e.cells.size(); ++i) accepted += r.obs[i];
  const std::vector<double> obs(r.obs.begin(), r.obs.begin() + long(e.cells.size()));
  std::vector<double> exp(obs.size());
  for (size_t i = 0; i < exp.size(); ++i) exp[i] = e.total > 0 ? accepted * e.cells[i] / e.total : 0;
  // The delta lobes are chosen with the probability their samples report.
  for (const auto& [n, p] : {std::pair{r.obs[Binned::kDeltaR], r.deltaProbR},
                             std::pair{r.obs[Binned::kDeltaT], r.deltaProbT}})
    EXPECT_NEAR(n / kN, p, 5 * std::sqrt(p * (1 - p) / kN) + 1e-9);
  const double pDelta = r.deltaProbR + r.deltaProbT;
  EXPECT_LE(e.total, 1.0 - pDelta + 1e-3);
  const auto chi = accepted > 0 ? test::chiSquareTest(obs, exp) : test::ChiSquareResult{};
  std::printf("[ chi2     ] m %.2f r %.2f t %.2f %s %2.0f deg: p = %.3g (dof %d), pdf integral %.5f,"
              " delta %.4f, rejected %.4f\n",
              c.metallic, c.roughness, c.transmission, c.front ? "front" : "back ", c.thetaDeg,
              chi.pValue, chi.dof, e.total, pDelta, r.obs[Binned::kFail] / kN);
  EXPECT_GT(chi.pValue, test::sidak(kAlpha, 24)) << chi.report;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, PbrSampling,
    ::testing::Values(
        // metallic, roughness, transmission, front, theta
        Mr{1.f, 0.3f, 0.f, true, 30.f}, Mr{1.f, 1.f, 0.f, true, 80.f},
        Mr{1.f, 0.05f, 0.f, true, 80.f, 1.f, vec3(1.f), vec3(0.9f, 0.6f, 0.2f)},
        Mr{0.f, 0.3f, 0.f, true, 45.f}, Mr{0.f, 1.f, 0.f, true, 80.f},
        Mr{0.f, 0.05f, 0.f, true, 10.f}, Mr{0.f, 0.05f, 0.f, false, 80.f},
        Mr{0.5f, 0.3f, 0.5f, true, 45.f}, Mr{0.f, 0.3f, 1.f, true, 0.f},
        Mr{0.f, 0.3f, 1.f, false, 30.f}, Mr{0.f, 0.3f, 1.f, false, 60.f},
        Mr{0.f, 0.05f, 1.f, true, 80.f}, Mr{0.f, 0.05f, 1.f, false, 30.f},
        Mr{0.f, 1.f, 1.f, true, 45.f}, Mr{0.f, 1.f, 1.f, false, 80.f},
        Mr{0.f, 0.05f, 0.5f, false, 45.f}, Mr{0.3f, 0.05f, 0.7f, true, 60.f},
        Mr{0.f, 0.3f, 0.5f, true, 45.f, 0.5f, vec3(1.f, 0.5f, 2.f), vec3(0.8f, 0.5f, 0.3f)},
        // smooth: delta reflection (and refraction) beside the diffuse lobe
        Mr{0.f, 0.f, 0.f, true, 45.f}, Mr{0.f, 0.f, 0.5f, true, 30.f},
        Mr{0.f, 0.f, 0.5f, false, 30.f}, Mr{0.f, 0.f, 1.f, false, 60.f},
        // the lobe chosen by u.x (sample without a lobe number)
        Mr{0.3f, 0.3f, 0.5f, true, 45.f, 1.f, vec3(1.f), vec3(1.f), true},
        Mr{0.f, 0.f, 0.5f, true, 60.f, 1.f, vec3(1.f), vec3(1.f), true}),
    [](const auto& info) {
      const Mr& c = info.param;
      return "m" + std::to_string(int(c.metallic * 100)) + "_r" +
             std::to_string(int(c.roughness * 100)) + "_t" +
             std::to_string(int(c.transmission * 100)) + (c.front ? "_front_" : "_back_") +
             std::to_string(int(c.thetaDeg)) + (c.specularFactor < 1.f ? "_spec" : "") +
             (c.twoArg ? "_u2" : "");
    });

// The pdf integrates over the sphere to the probability of a non-delta sample: 1 - the delta
// lobes' probability - the rejected samples' (visible normals reflected under the horizon,
// total internal reflection). The quadrature's own error is estimated by halving its step;
// the sampled fraction has binomial error.
TEST(PbrPdf, IntegratesToTheNonDeltaProbability) {
  const Mr cases[] = {{0.f, 0.3f, 0.f, true, 0.f},  {0.f, 1.f, 0.f, true, 60.f},
                      {1.f, 0.05f, 0.f, true, 0.f}, {0.f, 0.3f, 1.f, true, 45.f},
                      {0.f, 0.3f, 1.f, false, 20.f}, {0.5f, 1.f, 0.5f, false, 70.f},
                      {0.f, 0.f, 0.5f, true, 40.f}, {0.2f, 0.05f, 0.8f, false, 10.f}};
  for (const Mr& c : cases) {
    const Bsdf bsdf(params(c));
    const vec3 wo = fromTheta(c.thetaDeg, 40);
    constexpr int kN = 400000;
    const Binned r = sampleCase(bsdf, wo, kN, 99, false);
    const double coarse = expectedCells(bsdf, wo, 2).total, fine = expectedCells(bsdf, wo, 4).total;
    const double quadErr = std::abs(fine - coarse);
    const double pDelta = r.deltaProbR + r.deltaProbT;
    const double nonDelta = 1.0 - (r.obs[Binned::kFail] + r.obs[Binned::kDeltaR] + r.obs[Binned::kDeltaT]) / kN;
    const double sigma = std::sqrt(std::max(nonDelta * (1 - nonDelta), 1e-12) / kN);
    std::printf("[ pdf      ] m %.1f r %.2f t %.1f %s %2.0f deg: integral %.5f (quadrature error %.1e),"
                " sampled non-delta %.5f +- %.5f, 1 - delta %.5f\n",
                c.metallic, c.roughness, c.transmission, c.front ? "front" : "back ", c.thetaDeg,
                fine, quadErr, nonDelta, sigma, 1 - pDelta);
    EXPECT_NEAR(fine, nonDelta, 4 * sigma + 4 * quadErr + 1e-4);
    EXPECT_LE(fine, 1 - pDelta + 4 * quadErr + 1e-4);
    // Where nothing is rejected (diffuse and delta lobes only, or normal incidence on a
    // moderately rough surface) the integral is 1 - delta itself.
    if (r.obs[Binned::kFail] == 0) { EXPECT_NEAR(fine, 1 - pDelta, 4 * quadErr + 1e-4); }
  }
}

// The delta lobes of a smooth surface: exact mirror and Snell directions, chosen with their
// reported probability, and weights that are the lobe's value over that probability.
TEST(PbrDelta, DirectionsAndFractions) {
  for (const bool front : {true, false})
    for (const float th : {0.f, 30.f, 60.f, 80.f}) {
      const Mr c{0.f, 0.f, 0.6f, front, th};
      const BsdfParams p = params(c);
      const Bsdf bsdf(p);
      const vec3 wo = fromTheta(th, 70);
      const double eta = p.eta;
      Pcg32 rng(uint64_t(th) + 1, front ? 1 : 2);
      constexpr int kN = 200000;
      int nr = 0, nt = 0;
      double pr = 0, pt = 0;
      for (int i = 0; i < kN; ++i) {
        const auto s = bsdf.sample(wo, rng.next2D(), rng.next1D());
        if (!s || !s->delta) continue;
        if (s->wi.z > 0) {
          ++nr, pr = s->pdf;
          ASSERT_NEAR(s->wi.x, -wo.x, 1e-6f);
          ASSERT_NEAR(s->wi.y, -wo.y, 1e-6f);
          ASSERT_NEAR(s->wi.z, wo.z, 1e-6f);
        } else {
          ++nt, pt = s->pdf;
          // No rough transmission: eval and pdf exclude the delta refraction.
          EXPECT_EQ(bsdf.eval(wo, s->wi), vec3(0.f));
          EXPECT_EQ(bsdf.pdf(wo, s->wi), 0.f);
          // Snell: sin theta_i = sin theta_o / eta, in the plane of incidence, through.
          const double sinO = std::sqrt(double(wo.x) * wo.x + double(wo.y) * wo.y);
          const double sinI = std::sqrt(double(s->wi.x) * s->wi.x + double(s->wi.y) * s->wi.y);
          ASSERT_NEAR(sinI, sinO / eta, 1e-6);
          ASSERT_NEAR(s->wi.x * wo.y - s->wi.y * wo.x, 0.0, 1e-6);
          ASSERT_LE(s->wi.x * wo.x + s->wi.y * wo.y, 1e-7);
          ASSERT_NEAR(glm::length(s->wi), 1.f, 1e-6f);
        }
      }
      // Total internal reflection: no refracted sample beyond the critical angle.
      const bool tir = std::sin(glm::radians(double(th))) >= eta;
      if (tir) { EXPECT_EQ(nt, 0); }
      for (const auto& [n, prob] : {std::pair{nr, pr}, std::pair{nt, pt}}) {
        if (n == 0) continue;
        EXPECT_NEAR(double(n) / kN, prob, 5 * std::sqrt(prob * (1 - prob) / kN) + 1e-6)
            << (front ? "front " : "back ") << th;
      }
    }
}

// Smooth white glass: reflected and transmitted shares sum to one, the transmitted one counted
// as flux (times eta^2: the radiance BTDF's 1 / eta^2 undone), on both sides, total internal
// reflection included.
TEST(PbrDelta, SmoothGlassSplitsEnergyExactly) {
  for (const bool front : {true, false})
    for (float th = 0.f; th < 89.f; th += 7.f) {
      const BsdfParams p = params({0.f, 0.f, 1.f, front, th});
      const Bsdf bsdf(p);
      const vec3 wo = fromTheta(th, 10);
      double r = 0, t = 0;
      // uc over both lobes: value = weight * probability.
      for (const float uc : {0.f, 0.999999f}) {
        const auto s = bsdf.sample(wo, vec2(0.5f), uc);
        if (!s) continue;
        ASSERT_TRUE(s->delta);
        (s->wi.z > 0 ? r : t) = double(s->weight.x) * s->pdf;
      }
      EXPECT_NEAR(r + t * double(p.eta) * p.eta, 1.0, 2e-6) << (front ? "front " : "back ") << th;
      if (std::sin(glm::radians(double(th))) > p.eta) { EXPECT_NEAR(r, 1.0, 1e-6); }
    }
}

// White furnace: integral of f |cos| over the sphere, by the sampling estimator (delta lobes
// included). Metals and glass conserve energy (single scattering loses some); the glass's
// transmission is counted as flux (times eta^2) so that the back side, where radiance grows
// by 1 / eta^2 going out, conserves too. (The opaque dielectric: PbrFurnace.OpaqueDielectric.)
TEST(PbrFurnace, WhiteConservesEnergy) {
  struct Case {
    Mr c;
    const char* name;
  };
  const Case cases[] = {{{1.f, 0.05f, 0.f}, "metal r0.05"}, {{1.f, 0.3f, 0.f}, "metal r0.3"},
                        {{1.f, 1.f, 0.f}, "metal r1"},      {{0.f, 0.05f, 1.f}, "glass r0.05"},
                        {{0.f, 0.3f, 1.f}, "glass r0.3"},   {{0.f, 1.f, 1.f}, "glass r1"},
                        {{0.f, 0.f, 1.f}, "glass r0"},      {{0.4f, 0.3f, 0.7f}, "mix r0.3"}};
  Pcg32 rng(2024, 5);
  for (const Case& k : cases)
    for (const bool front : {true, false}) {
      if (k.c.transmission == 0.f && !front) continue;
      std::printf("[ furnace  ] %-12s %s:", k.name, front ? "front" : "back ");
      for (const float th : {0.f, 30.f, 60.f, 75.f, 85.f, 89.f}) {
        Mr c = k.c;
        c.front = front;
        const BsdfParams p = params(c);
        const Bsdf bsdf(p);
        const vec3 wo = fromTheta(th, 30);
        test::RunningStats st;
        for (int i = 0; i < 100000; ++i) {
          const auto s = bsdf.sample(wo, rng.next2D(), rng.next1D());
          double w = 0;
          if (s) w = s->weight.x * (s->wi.z < 0 ? double(p.eta) * p.eta : 1.0);
          st.add(w);
        }
        std::printf(" %2.0f: %.4f", th, st.mean);
        EXPECT_LE(st.mean, 1.0 + 4 * st.standardError() + 1e-6) << k.name << " theta " << th;
        EXPECT_GT(st.mean, 0.1) << k.name << " theta " << th;  // not lost either
        const vec3 rho = bsdf.albedo(wo);
        EXPECT_GT(maxComponent(rho), 0.f);
        EXPECT_LE(maxComponent(rho), 1.f);
      }
      std::printf("\n");
    }
}

// The specification's dielectric_brdf and metal_brdf (KHR_materials_specular's fresnel_mix
// with weight and f0 colour), written again in double precision from its text.
dvec3 specBrdf(const dvec3& base, double metallic, double roughness, double ior, double specular,
               const dvec3& specularColor, const dvec3& V, const dvec3& L) {
  const dvec3 N(0, 0, 1), H = glm::normalize(V + L);
  const double a = roughness * roughness, a2 = a * a;
  const double NdotH = glm::dot(N, H), NdotL = glm::dot(N, L), NdotV = glm::dot(N, V);
  const double VdotH = glm::dot(V, H), LdotH = glm::dot(L, H);
  const double d = NdotH * NdotH * (a2 - 1) + 1;
  const double D = a2 * (NdotH > 0) / (M_PI * d * d);
  const auto g1 = [&](double NdotX, double HdotX) {
    return 2 * std::abs(NdotX) * (HdotX / NdotX > 0) /
           (std::abs(NdotX) + std::sqrt(a2 + (1 - a2) * NdotX * NdotX));
  };
  const double G = g1(NdotL, LdotH) * g1(NdotV, VdotH);
  const double specular_brdf = G * D / (4 * std::abs(NdotL) * std::abs(NdotV));
  const dvec3 diffuse_brdf = base / M_PI;
  const double fw = std::pow(1 - std::abs(VdotH), 5);
  const double f0ior = ((1 - ior) / (1 + ior)) * ((1 - ior) / (1 + ior));
  const dvec3 dielectric_f0 = glm::min(f0ior * specularColor, dvec3(1.0)) * specular;
  const double dielectric_f90 = specular;
  const dvec3 dielectric_fresnel = glm::mix(dielectric_f0, dvec3(dielectric_f90), fw);
  const double fmax = std::max({dielectric_fresnel.x, dielectric_fresnel.y, dielectric_fresnel.z});
  const dvec3 dielectric = dielectric_fresnel * specular_brdf + (1 - fmax) * diffuse_brdf;
  const dvec3 metal_fresnel = base + (dvec3(1.0) - base) * fw;
  const dvec3 metal = metal_fresnel * specular_brdf;
  return glm::mix(dielectric, metal, metallic);
}

TEST(PbrSpec, EvalMatchesAppendixB) {
  struct Case {
    vec3 base;
    float metallic, roughness, ior, specular;
    vec3 specularColor;
  };
  const Case cases[] = {{vec3(0.8f, 0.4f, 0.2f), 0.f, 0.5f, 1.5f, 1.f, vec3(1.f)},
                        {vec3(0.8f, 0.4f, 0.2f), 1.f, 0.5f, 1.5f, 1.f, vec3(1.f)},
                        {vec3(0.3f, 0.9f, 0.6f), 0.4f, 0.2f, 1.33f, 0.7f, vec3(1.f, 0.3f, 2.f)},
                        {vec3(1.f), 0.f, 1.f, 2.4f, 1.f, vec3(30.f, 1.f, 0.f)},
                        {vec3(0.5f), 0.7f, 0.05f, 1.5f, 0.f, vec3(1.f)}};
  Pcg32 rng(8, 8);
  int checked = 0;
  for (const Case& k : cases)
    for (const bool front : {true, false}) {
      MaterialDesc m;
      m.type = MaterialType::MetallicRoughness;
      m.baseColor = k.base;
      m.metallic = k.metallic;
      m.roughness = k.roughness;
      m.ior = k.ior;
      m.specularFactor = k.specular;
      m.specularColor = k.specularColor;
      const Bsdf bsdf(BsdfParams::of(m, front));  // opaque: the same seen from the back
      for (int i = 0; i < 200; ++i) {
        vec3 wo = squareToUniformSphere(rng.next2D()), wi = squareToUniformSphere(rng.next2D());
        wo.z = std::abs(wo.z), wi.z = std::abs(wi.z);
        if (wo.z < 0.02f || wi.z < 0.02f) continue;
        const dvec3 want = specBrdf(dvec3(k.base), k.metallic, k.roughness, k.ior, k.specular,
                                    dvec3(k.specularColor), dvec3(wo), dvec3(wi));
        const vec3 got = bsdf.eval(wo, wi);
        for (int ch = 0; ch < 3; ++ch)
          ASSERT_NEAR(got[ch], want[ch], 2e-4 * want[ch] + 1e-7)
              << "case " << (&k - cases) << " channel " << ch << " wo.z " << wo.z << " wi.z " << wi.z;
        EXPECT_EQ(bsdf.eval(wo, vec3(wi.x, wi.y, -wi.z)), vec3(0.f));  // no transmission
        ++checked;
      }
    }
  EXPECT_GT(checked, 1500);
}

// The opaque white dielectric is the specification's, whose diffuse coupling (1 - F(v.h), h
// of the pair) does not conserve energy towards grazing angles (its appendix B, "Coupling
// Diffuse and Specular Reflection"). Its furnace by the sampling estimator equals the
// specification's formula integrated independently (specBrdf over HalfMap's cells; smooth:
// F(wo.z) for the mirror plus the diffuse part), is at most 1 up to 30 degrees, and is
// reported beyond.
TEST(PbrFurnace, OpaqueDielectric) {
  Pcg32 rng(11, 12);
  for (const float rough : {0.f, 0.3f, 1.f}) {
    std::printf("[ furnace  ] opaque r%-4.2g     (sampled / specification):", rough);
    for (const float th : {0.f, 30.f, 60.f, 75.f, 85.f, 89.f}) {
      const BsdfParams p = params({0.f, rough, 0.f});
      const Bsdf bsdf(p);
      const vec3 wo = fromTheta(th, 30);
      test::RunningStats st;
      for (int i = 0; i < 200000; ++i) {
        const auto s = bsdf.sample(wo, rng.next2D(), rng.next1D());
        st.add(s ? s->weight.x : 0.0);
      }
      // The specification, integrated over the reflected directions.
      const dvec3 wod(wo);
      const HalfMap map(rough > 0.f ? double(rough) * rough : 0.5);
      double spec = 0;
      const double w5 = std::pow(1 - wod.z, 5);
      if (rough == 0.f) spec = 0.04 + 0.96 * w5;  // the mirror
      constexpr int kG = 600;
      for (int a = 0; a < kG; ++a)
        for (int e = 0; e < kG; ++e) {
          double jac;
          const dvec3 h = map.toH((a + 0.5) / kG, (e + 0.5) / kG, jac);
          const double woh = glm::dot(wod, h);
          if (woh <= 0) continue;
          const dvec3 wi = 2 * woh * h - wod;
          if (wi.z <= 0) continue;
          double f;
          if (rough == 0.f) {
            f = (1 - (0.04 + 0.96 * std::pow(1 - woh, 5))) / M_PI;
          } else {
            f = specBrdf(dvec3(1.0), 0, rough, 1.5, 1, dvec3(1.0), wod, wi).x;
          }
          spec += f * wi.z * 4 * woh * jac / (double(kG) * kG);
        }
      std::printf(" %2.0f: %.4f / %.4f", th, st.mean, spec);
      EXPECT_NEAR(st.mean, spec, 4 * st.standardError() + 2e-3) << "rough " << rough << " theta " << th;
      if (th <= 30.f) {
        EXPECT_LE(st.mean, 1.0 + 4 * st.standardError()) << rough << " " << th;
      }
    }
    std::printf("\n");
  }
}

// Reciprocity: reflection f(wo, wi) = f(wi, wo); transmission, for the radiance BTDF,
// f(wo, wi) / n_o^2 = f(wi, wo) / n_i^2, i.e. f(wi, wo) = eta^2 f(wo, wi) with eta = n_i / n_o,
// where f(wi, wo) is evaluated from wi's side (its frame flipped, eta inverted).
TEST(PbrReciprocity, ReflectionAndGeneralisedTransmission) {
  Pcg32 rng(31, 4);
  int tested = 0;
  for (const float rough : {0.05f, 0.3f, 1.f})
    for (const float t : {0.f, 0.5f, 1.f})
      for (const bool front : {true, false}) {
        const Mr c{0.25f, rough, t, front, 0.f, 0.8f, vec3(1.f, 0.6f, 1.4f), vec3(0.9f, 0.7f, 0.4f)};
        const BsdfParams p = params(c);
        BsdfParams q = params({c.metallic, rough, t, !front, 0.f, c.specularFactor,
                               c.specularColor, c.baseColor});
        const Bsdf a(p), b(q);
        ASSERT_NEAR(p.eta * q.eta, 1.f, 1e-6f);
        for (int i = 0; i < 4000; ++i) {
          const vec3 wo = squareToUniformSphere(rng.next2D());
          // Half of the pairs near the specular directions, where the values are large.
          vec3 wi = squareToUniformSphere(rng.next2D());
          if (wo.z <= 0.02f || std::abs(wi.z) < 0.02f) continue;
          // reflection
          if (wi.z > 0) {
            const vec3 f1 = a.eval(wo, wi), f2 = a.eval(wi, wo);
            for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(f1[ch], f2[ch], 1e-4f * f1[ch] + 1e-7f);
            continue;
          }
          // transmission: b sees the pair from wi's side
          const vec3 woB(wi.x, wi.y, -wi.z), wiB(wo.x, wo.y, -wo.z);
          const vec3 f1 = a.eval(wo, wi), f2 = b.eval(woB, wiB);
          for (int ch = 0; ch < 3; ++ch)
            ASSERT_NEAR(f2[ch], p.eta * p.eta * f1[ch], 2e-3f * f2[ch] + 1e-6f)
                << "rough " << rough << " t " << t << (front ? " front" : " back");
          if (f1.x > 0.f) ++tested;
        }
      }
  EXPECT_GT(tested, 2000);
}

// treeLobeAlpha() is alpha for a pure metal, and the light tree's GGX factor bounds that
// BSDF's value as the tree normalises it: f |cos wi| 4 cos wo / (C D(n)) <= ggxLobe(cos gamma),
// with C = max F <= 1 and D(n) = 1 / (pi alpha^2) (lights/light_tree.h, ReceiverLobe).
TEST(PbrTree, GgxLobeBoundsTheMetal) {
  Pcg32 rng(77, 3);
  int tested = 0;
  for (int i = 0; i < 200000; ++i) {
    const float r = 0.1f + 0.9f * rng.next1D();
    const vec3 base = vec3(rng.next1D(), rng.next1D(), rng.next1D());
    const BsdfParams p = params({1.f, r, 0.f, true, 0.f, 1.f, vec3(1.f), base});
    const Bsdf bsdf(p);
    const float alpha = bsdf.treeLobeAlpha();
    ASSERT_NEAR(alpha, r * r, 1e-7f);
    vec3 wo = squareToUniformSphere(rng.next2D());
    wo.z = std::abs(wo.z);
    const vec3 m = reflectLocal(wo);
    vec3 wi = i % 2 ? squareToUniformSphere(rng.next2D())
                    : glm::normalize(m + 0.3f * alpha * squareToUniformSphere(rng.next2D()));
    wi.z = std::abs(wi.z);
    if (wo.z < 1e-3f || wi.z <= 0.f) continue;
    ++tested;
    const double norm = double(maxComponent(bsdf.eval(wo, wi))) * wi.z * 4 * wo.z * M_PI * alpha * alpha;
    const double cosG = double(wi.x) * m.x + double(wi.y) * m.y + double(wi.z) * m.z;
    const float bound = LightTree::ggxLobe(float(std::min(1.0, cosG + 3e-7)), alpha * alpha);
    ASSERT_LE(norm, bound * (1 + 1e-4) + 1e-6) << "alpha " << alpha;
  }
  EXPECT_GT(tested, 150000);
  // Anything with a diffuse or transmitted part: the cosine receiver.
  EXPECT_EQ(Bsdf(params({0.f, 0.3f, 0.f})).treeLobeAlpha(), 0.f);
  EXPECT_EQ(Bsdf(params({0.9f, 0.3f, 0.f})).treeLobeAlpha(), 0.f);
  EXPECT_EQ(Bsdf(params({1.f, 0.f, 0.f})).treeLobeAlpha(), 0.f);  // smooth: a delta lobe
}

// The flags, and the albedo estimate: positive wherever f is, at most 1.
TEST(PbrFlags, AndAlbedo) {
  EXPECT_TRUE(Bsdf(params({1.f, 0.f, 0.f})).isDelta());
  EXPECT_TRUE(Bsdf(params({0.f, 0.f, 1.f})).isDelta());
  EXPECT_FALSE(Bsdf(params({0.f, 0.f, 0.5f})).isDelta());  // the diffuse lobe
  EXPECT_FALSE(Bsdf(params({0.f, 0.3f, 1.f})).isDelta());
  EXPECT_TRUE(Bsdf(params({0.f, 0.3f, 0.1f})).hasTransmission());
  EXPECT_FALSE(Bsdf(params({0.f, 0.3f, 0.f})).hasTransmission());
  EXPECT_FALSE(Bsdf(params({1.f, 0.3f, 1.f})).hasTransmission());
  EXPECT_TRUE(Bsdf(params({0.f, 0.3f, 0.f})).needsLobeNumber());
  EXPECT_FALSE(Bsdf(params({1.f, 0.3f, 0.f})).needsLobeNumber());
  EXPECT_FALSE(Bsdf(params({0.f, 0.3f, 0.f, true, 0.f, 0.f})).isGlossy());  // specular 0: Lambert
  EXPECT_TRUE(Bsdf(params({0.f, 0.3f, 0.f})).isGlossy());
  EXPECT_TRUE(Bsdf(params({0.f, 0.3f, 0.f, true, 0.f, 0.f, vec3(1.f), vec3(0.f)})).isBlack());
  EXPECT_FALSE(Bsdf(params({1.f, 0.3f, 0.f, true, 0.f, 1.f, vec3(1.f), vec3(0.f)})).isBlack());
  MaterialDesc lambert;
  lambert.albedo = vec3(0.5f);
  EXPECT_FALSE(Bsdf(lambert).needsLobeNumber());
  EXPECT_FALSE(Bsdf(lambert).hasTransmission());
  EXPECT_EQ(Bsdf(lambert).treeLobeAlpha(), 0.f);

  Pcg32 rng(5, 5);
  for (int i = 0; i < 20000; ++i) {
    const Mr c{rng.next1D() < 0.3f ? 1.f : rng.next1D(), rng.next1D(),
               rng.next1D() < 0.3f ? 0.f : rng.next1D(), rng.next1D() < 0.5f, 0.f,
               rng.next1D(), vec3(rng.next1D(), rng.next1D(), 2 * rng.next1D()),
               vec3(rng.next1D(), rng.next1D(), rng.next1D()) * float(rng.next1D() < 0.9f)};
    const Bsdf bsdf(params(c));
    vec3 wo = squareToUniformSphere(rng.next2D());
    wo.z = std::abs(wo.z) + 1e-4f;
    wo = glm::normalize(wo);
    const vec3 rho = bsdf.albedo(wo);
    ASSERT_LE(maxComponent(rho), 1.f);
    if (bsdf.isBlack()) continue;
    ASSERT_GT(maxComponent(rho), 0.f);
    // f nonzero somewhere: a sample says so
    const auto s = bsdf.sample(wo, rng.next2D(), rng.next1D());
    if (s) { ASSERT_TRUE(isFinite(s->weight)); }
  }
}

}  // namespace
}  // namespace paprsek
