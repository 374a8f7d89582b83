#include "shipland/render/camera_response.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "shipland/core/error.hpp"

namespace shipland::render {

void CameraResponseParams::check() const {
  if (!(std::isfinite(knee_dn) && knee_dn >= 16.0 && knee_dn <= 250.0))
    throw InputError(fmt::format("camera_response.knee_dn = {}: expected 16 .. 250", knee_dn));
  const double min_sat = 255.0 + (255.0 - knee_dn);
  if (!(std::isfinite(saturation_dn) && saturation_dn >= min_sat && saturation_dn <= 1e6))
    throw InputError(fmt::format("camera_response.saturation_dn = {}: expected {} .. 1e6 (above 255 + (255 - knee_dn))",
                                 saturation_dn, min_sat));
}

CameraResponse::CameraResponse(const CameraResponseParams& params) : params_(params) {
  params_.check();
  const double h = 255.0 - params_.knee_dn, xs = params_.saturation_dn - params_.knee_dn;
  c_ = h * xs / (xs - h);  // x_s / (1 + x_s / c) = h
  kneef_ = static_cast<float>(params_.knee_dn);
  inv_cf_ = static_cast<float>(1.0 / c_);
  for (int v = 0; v < 256; ++v) exposure_of_u8_[static_cast<std::size_t>(v)] = static_cast<float>(to_exposure(v));
}

const CameraResponse& CameraResponse::standard() {
  static const CameraResponse response{};
  return response;
}

double CameraResponse::to_output(double E) const {
  const double k = params_.knee_dn;
  if (!(E > 0.0)) return 0.0;
  if (E <= k) return E;
  if (E >= params_.saturation_dn) return 255.0;
  const double x = E - k;
  return std::min(255.0, k + x / (1.0 + x / c_));
}

double CameraResponse::to_exposure(double v) const {
  const double k = params_.knee_dn;
  if (!(v > 0.0)) return 0.0;
  if (v <= k) return v;
  if (v >= 255.0) return params_.saturation_dn;
  const double y = v - k;
  return k + y / (1.0 - y / c_);
}

double CameraResponse::slope(double E) const {
  if (E <= params_.knee_dn) return E < 0.0 ? 0.0 : 1.0;
  if (E >= params_.saturation_dn) return 0.0;
  const double q = 1.0 + (E - params_.knee_dn) / c_;
  return 1.0 / (q * q);
}

}  // namespace shipland::render
