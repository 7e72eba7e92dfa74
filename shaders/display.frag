// The viewer's display shader: maps a view image (app/viewer/ui/views.h) to display colours.
//   uEncoding 0  radiance: x 2^exposure, optional filmic curve, sRGB transfer curve
//             1  direct values in [0, 1] (normals, albedo): sRGB transfer curve only
//             2  one value per pixel (.r) as false colour on a log10 scale over uLogRange;
//                NaN (no estimate) shows grey
//             3  signed RGB: the channel mean x 2^exposure on a diverging map (red: image
//                brighter than the reference, blue: darker), sRGB transfer curve
//             4  one value per pixel (.r) in [0, 1] as false colour on a linear scale; NaN
//                (no data) shows grey
// Keep in sync with viewer::Encoding.
#version 330 core

in vec2 vUv;
out vec4 fragColor;

uniform sampler2D uImage;
uniform int uEncoding;
uniform float uExposure;   // stops
uniform int uFilmic;       // 0: clamp, 1: filmic curve
uniform vec2 uLogRange;    // log10 of the false-colour range's ends
uniform vec3 uColormap[9]; // viewer::falseColourTable(), already display-referred

// IEC 61966-2-1 sRGB transfer curve.
vec3 srgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  vec3 lo = 12.92 * c;
  vec3 hi = 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055;
  return mix(lo, hi, step(vec3(0.0031308), c));
}

// Filmic curve: Narkowicz's 2015 rational fit of the ACES reference rendering transform,
// y = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14).
vec3 filmic(vec3 x) {
  x = max(x, vec3(0.0));
  return clamp(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

vec3 falseColour(float t) {
  float x = clamp(t, 0.0, 1.0) * 8.0;
  int i = min(int(x), 7);
  return mix(uColormap[i], uColormap[i + 1], x - float(i));
}

void main() {
  vec3 v = texture(uImage, vUv).rgb;
  vec3 c;
  if (uEncoding == 0) {
    c = v * exp2(uExposure);
    c = srgb(uFilmic == 1 ? filmic(c) : c);
  } else if (uEncoding == 1) {
    c = srgb(v);
  } else if (uEncoding == 2) {
    float s = v.r;
    if (isnan(s)) {
      c = vec3(0.35);
    } else {
      float l = s > 0.0 ? log(s) / log(10.0) : uLogRange.x;
      c = falseColour((l - uLogRange.x) / (uLogRange.y - uLogRange.x));
    }
  } else if (uEncoding == 4) {
    c = isnan(v.r) ? vec3(0.35) : falseColour(v.r);
  } else {
    float d = (v.r + v.g + v.b) / 3.0 * exp2(uExposure);
    float t = d / (1.0 + abs(d));
    c = srgb(t >= 0.0 ? t * vec3(1.0, 0.3, 0.1) : -t * vec3(0.1, 0.4, 1.0));
  }
  fragColor = vec4(c, 1.0);
}
