#include "palace/camera/model_conversion.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <string>

#include "palace/camera/radial_polynomial.hpp"

namespace palace::camera {

Expected<TsaiToCahvorResult> TsaiToCahvor(const TsaiModel& tsai) {
  PALACE_RETURN_IF_ERROR(tsai.Validate());
  if (!tsai.size.known()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "the Tsai model has no image dimensions; they bound the distortion fit");
  }
  // Largest distorted normalised radius in the image: at one of the corners.
  double r_max = 0;
  for (double u : {-0.5, tsai.size.width_px - 0.5}) {
    for (double v : {-0.5, tsai.size.height_px - 0.5}) {
      const double y_d = (v - tsai.cy_px) / tsai.fy_px;
      const double x_d = (u - tsai.cx_px - tsai.skew_px * y_d) / tsai.fx_px;
      r_max = std::max(r_max, std::hypot(x_d, y_d));
    }
  }
  const Eigen::Vector3d tsai_poly(0.0, tsai.kappa, 0.0);
  if (RadialPolynomialFold(tsai_poly) <= r_max) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "kappa = " + std::to_string(tsai.kappa) +
                         " folds the image back inside its corners; not a usable lens model");
  }

  const RigidTransform T_world_from_camera = tsai.T_camera_from_world.Inverse();
  const Eigen::Matrix3d& R = T_world_from_camera.R;
  const Eigen::Vector3d A = R.col(2);
  const Eigen::Vector3d H = tsai.fx_px * R.col(0) + tsai.skew_px * R.col(1) + tsai.cx_px * A;
  const Eigen::Vector3d V = tsai.fy_px * R.col(1) + tsai.cy_px * A;
  const CahvModel cahv(T_world_from_camera.t, A, H, V, tsai.size);

  // CAHVOR distorts x_d = x_u (1 + R0 + R1 r_u² + R2 r_u⁴); Tsai has r_u = r_d (1 + κ r_d²).
  // Fit (R0, R1, R2) so that the distorted radii agree, weighted to pixel units.
  constexpr int kSamples = 256;
  const double f = std::max(tsai.fx_px, tsai.fy_px);
  Eigen::Matrix<double, kSamples, 3> M;
  Eigen::Matrix<double, kSamples, 1> b;
  Eigen::Matrix<double, kSamples, 1> r_d_samples, r_u_samples;
  for (int i = 0; i < kSamples; ++i) {
    const double r_d = r_max * (i + 1) / kSamples;
    const double r_u = RadialPolynomial(tsai_poly, r_d);
    const double w = f * r_u;
    M.row(i) << w, w * r_u * r_u, w * r_u * r_u * r_u * r_u;
    b(i) = w * (r_d / r_u - 1.0);
    r_d_samples(i) = r_d;
    r_u_samples(i) = r_u;
  }
  Eigen::Vector3d R_coeffs = Eigen::Vector3d::Zero();
  if (tsai.kappa != 0.0) R_coeffs = M.colPivHouseholderQr().solve(b);

  TsaiToCahvorResult result{CahvorModel(cahv, A, R_coeffs), 0.0};
  for (int i = 0; i < kSamples; ++i) {
    const double r_d_cahvor = RadialPolynomial(R_coeffs, r_u_samples(i));
    result.max_error_px = std::max(result.max_error_px, f * std::abs(r_d_cahvor - r_d_samples(i)));
  }
  return result;
}

Expected<CahvModel> CahvorToCahv(const CahvorModel& model, double max_error_px) {
  PALACE_RETURN_IF_ERROR(model.Validate());
  if (!model.size().known()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "the CAHVOR model has no image dimensions; they bound the check that its "
                     "distortion is negligible");
  }
  const CahvModel& cahv = model.cahv();
  double worst = 0;
  constexpr int kSteps = 16;
  for (int i = 0; i <= kSteps; ++i) {
    for (int j = 0; j <= kSteps; ++j) {
      const Eigen::Vector2d q((model.size().width_px - 1.0) * i / kSteps,
                              (model.size().height_px - 1.0) * j / kSteps);
      Ray ray;
      Eigen::Vector2d q_cahv;
      if (!model.Unproject(q, &ray) || !cahv.Project(ray.origin + ray.direction, &q_cahv)) {
        return MakeError(ErrorCode::kInvalidArgument,
                         "pixel outside the CAHVOR model's valid region");
      }
      worst = std::max(worst, (q_cahv - q).norm());
    }
  }
  if (worst > max_error_px) {
    return MakeError(ErrorCode::kUnsupported, "the model's distortion moves pixels by up to " +
                                                  std::to_string(worst) +
                                                  " px; dropping O and R would lose it (limit " +
                                                  std::to_string(max_error_px) + " px)");
  }
  return cahv;
}

}  // namespace palace::camera
