// The environment: an infinitely distant sphere of radiance around the scene, from an
// equirectangular (latitude-longitude) image, or a constant colour (a 1 x 1 map).
//
// Direction convention (+Y up): for a direction (x, y, z) at angle theta from +Y,
//   u = 0.5 + atan2(z, x) / (2 pi),  v = theta / pi,
// with (u, v) = (0, 0) the top-left corner of the image. The centre of the image looks along +X,
// u = 0.75 along +Z, the top row is +Y. This is Blender's world mapping after its Z-up frame is
// turned into Y-up by (x, y, z) = (x_B, z_B, -y_B). `rotation` turns the map about +Y.
//
// Importance sampling picks a texel with probability proportional to its luminance times its
// solid angle, then a direction uniformly in solid angle inside it: the density is constant
// per texel, pdf = P(texel) / solid_angle(texel), so nothing divides by sin(theta) and the pdf
// is positive wherever the radiance is, poles included.
#pragma once

#include <string>
#include <vector>

#include "core/math.h"
#include "sampling/distribution2d.h"

namespace paprsek {

struct EnvironmentSample {
  vec3 direction;  ///< unit, world (local) frame
  vec3 radiance;
  float pdf;  ///< solid angle
};

class EnvironmentMap {
 public:
  /// `texels` row-major from the top-left, non-negative; `rotationDeg` about +Y.
  EnvironmentMap(int width, int height, std::vector<vec3> texels, float rotationDeg);

  vec3 eval(const vec3& direction) const;
  float pdf(const vec3& direction) const;
  EnvironmentSample sample(vec2 u) const;

  /// Integral of luminance over the sphere (W / m^2 / sr x sr).
  double integratedLuminance() const { return integral_; }
  int width() const { return width_; }
  int height() const { return height_; }

  /// Texel containing a direction (for tests).
  void texelOf(const vec3& direction, int& column, int& row) const;
  /// Probability that sample() picks texel (column, row).
  float texelPmf(int column, int row) const { return dist_.pmf(column, row); }
  /// Solid angle of a texel row.
  double texelSolidAngle(int row) const { return rowSolidAngle_[size_t(row)]; }

 private:
  vec3 toMap(const vec3& d) const {  // rotate world -> map frame
    return vec3(cosR_ * d.x + sinR_ * d.z, d.y, -sinR_ * d.x + cosR_ * d.z);
  }
  vec3 fromMap(const vec3& d) const {
    return vec3(cosR_ * d.x - sinR_ * d.z, d.y, sinR_ * d.x + cosR_ * d.z);
  }

  int width_, height_;
  std::vector<vec3> texels_;
  std::vector<double> rowSolidAngle_;  // per texel of the row
  std::vector<float> rowCosTop_;       // cos(theta) at the top edge of each row (+1 at row 0)
  float cosR_, sinR_;
  Distribution2D dist_;
  double integral_ = 0.0;
};

}  // namespace paprsek
