#include "lights/environment.h"

#include "core/trig.h"

namespace paprsek {

EnvironmentMap::EnvironmentMap(int width, int height, std::vector<vec3> texels, float rotationDeg)
    : width_(width), height_(height), texels_(std::move(texels)) {
  const double r = glm::radians(double(rotationDeg));
  cosR_ = float(std::cos(r));
  sinR_ = float(std::sin(r));
  rowSolidAngle_.resize(size_t(height));
  rowCosTop_.resize(size_t(height) + 1);
  const double dPhi = 2.0 * M_PI / width;
  for (int row = 0; row <= height; ++row)
    rowCosTop_[size_t(row)] = float(std::cos(M_PI * row / height));
  rowCosTop_[0] = 1.f;
  rowCosTop_[size_t(height)] = -1.f;
  std::vector<double> w(size_t(width) * height);
  for (int row = 0; row < height; ++row) {
    const double c0 = std::cos(M_PI * row / height), c1 = std::cos(M_PI * (row + 1) / height);
    rowSolidAngle_[size_t(row)] = dPhi * (c0 - c1);
    for (int col = 0; col < width; ++col) {
      const size_t i = size_t(row) * width + col;
      w[i] = double(luminance(texels_[i])) * rowSolidAngle_[size_t(row)];
      integral_ += w[i];
    }
  }
  dist_ = Distribution2D(w, width, height);
}

void EnvironmentMap::texelOf(const vec3& direction, int& column, int& row) const {
  const vec3 d = toMap(direction);
  const float u = 0.5f + std::atan2(d.z, d.x) * kInv2Pi;
  const float v = std::acos(std::clamp(d.y, -1.f, 1.f)) * kInvPi;
  column = std::clamp(int(u * float(width_)), 0, width_ - 1);
  row = std::clamp(int(v * float(height_)), 0, height_ - 1);
}

vec3 EnvironmentMap::eval(const vec3& direction) const {
  int col, row;
  texelOf(direction, col, row);
  return texels_[size_t(row) * width_ + col];
}

float EnvironmentMap::pdf(const vec3& direction) const {
  if (!(integral_ > 0.0)) return 0.f;
  int col, row;
  texelOf(direction, col, row);
  return float(dist_.pmf(col, row) / rowSolidAngle_[size_t(row)]);
}

EnvironmentSample EnvironmentMap::sample(vec2 u) const {
  EnvironmentSample s{vec3(0.f), vec3(0.f), 0.f};
  if (!(integral_ > 0.0)) return s;
  int col, row;
  vec2 c;
  dist_.sample(u, col, row, c);
  // Uniform in solid angle inside the texel: cos(theta) uniform between the row's edges.
  const float cosT =
      rowCosTop_[size_t(row)] + c.y * (rowCosTop_[size_t(row) + 1] - rowCosTop_[size_t(row)]);
  const float sinT = safeSqrt(1.f - cosT * cosT);
  const SinCos phi = sinCosTurns((float(col) + c.x) / float(width_) - 0.5f);
  s.direction = fromMap(vec3(sinT * phi.c, cosT, sinT * phi.s));
  s.radiance = texels_[size_t(row) * width_ + col];
  s.pdf = float(dist_.pmf(col, row) / rowSolidAngle_[size_t(row)]);
  return s;
}

}  // namespace paprsek
