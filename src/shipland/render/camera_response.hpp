#pragma once
// The camera's response: from the sensor's linear exposure to the 8-bit output value.
//
// Model. Light is handled in linear units "linear DN": the exposure E of a pixel, scaled so that
// the response is the identity E -> E below the knee (E <= knee_dn). Above the knee a soft shoulder
// (Reinhard's x / (1 + x / c), slope 1 at the knee, so the curve is C1) compresses highlights, like
// the knee circuit or the gamma/filmic shoulder of a real camera, until the sensor saturates (its
// full well) at E = saturation_dn, where the output reaches 255:
//
//   T(E) = E                                 for 0 <= E <= k
//   T(E) = k + x / (1 + x / c),  x = E - k   for k < E < E_sat,  c = h x_s / (x_s - h),
//                                            h = 255 - k, x_s = E_sat - k  (so T(E_sat) = 255)
//   T(E) = 255                               for E >= E_sat (sensor saturation)
//
// The renderer's 8-bit colours (scene.hpp) are the camera's OUTPUT at illumination 1x: a rendered
// value v stands for the exposure T^-1(v). Lighting (global gain, gradient, glare, shadows), the
// optics (blur, defocus) and sensor noise act on the exposure; T then gives the output. A frame at
// 1x without effects is therefore unchanged, and with the default parameters the white marks (235)
// stand for E = 466: about 1.7 times more light fits before they saturate, and at 2x the grey pad
// (128 -> E 256 -> 198 DN) stays far below them. The defaults are estimates (no camera measured).
#include <array>

namespace shipland::render {

struct CameraResponseParams {
  double knee_dn = 128.0;        ///< output (= exposure) below which the response is linear, DN (estimate)
  double saturation_dn = 800.0;  ///< exposure at which the sensor saturates (output 255), linear DN (estimate)
  /// Throws InputError naming the parameter: needs 16 <= knee_dn <= 250 and
  /// saturation_dn >= 255 + (255 - knee_dn) (room for a shoulder of slope <= 1).
  void check() const;
};

class CameraResponse {
 public:
  explicit CameraResponse(const CameraResponseParams& params = {});
  /// The default response (CameraResponseParams{}), shared by the rasteriser's shadows and the effects.
  static const CameraResponse& standard();

  const CameraResponseParams& params() const { return params_; }
  /// Output value (0..255, not rounded) of exposure E (linear DN; negative = 0).
  double to_output(double exposure) const;
  /// Exposure of an output value v in [0, 255] (the inverse of to_output; 255 -> saturation_dn).
  double to_exposure(double output_dn) const;
  /// d output / d exposure at E (1 below the knee, 0 beyond saturation).
  double slope(double exposure) const;
  /// Exposure of each 8-bit output value (table of to_exposure).
  const std::array<float, 256>& exposure_of_u8() const { return exposure_of_u8_; }
  /// The float form of to_output used in the per-pixel loops (vectorisable: no table, no branch).
  float to_output_f(float exposure) const {
    const float x = exposure > kneef_ ? exposure - kneef_ : 0.0f;
    const float lin = exposure < kneef_ ? exposure : kneef_;
    const float y = lin + x / (1.0f + x * inv_cf_);
    return y < 0.0f ? 0.0f : (y > 255.0f ? 255.0f : y);
  }
  /// Shadow or lighting factor m (>= 0) applied in linear light to an output value v: T(m T^-1(v)).
  double shade(double output_dn, double factor) const { return to_output(factor * to_exposure(output_dn)); }

 private:
  CameraResponseParams params_;
  double c_ = 0.0;  ///< shoulder constant c, linear DN
  float kneef_ = 0.0f, inv_cf_ = 0.0f;
  std::array<float, 256> exposure_of_u8_{};
};

}  // namespace shipland::render
