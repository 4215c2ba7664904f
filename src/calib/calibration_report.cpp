#include "palace/calib/calibration_report.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

namespace palace::calib {
namespace {

using nlohmann::json;

// NaN is not JSON: write null for it.
json Number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json Vector(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

json CameraJson(const CameraResult& c) {
  const auto& k = c.intrinsics;
  json t = {{"fx_px", c.tsai.fx_px}, {"fy_px", c.tsai.fy_px}, {"cx_px", c.tsai.cx_px},
            {"cy_px", c.tsai.cy_px}, {"kappa", c.tsai.kappa}, {"rms_px", Number(c.tsai_rms_px)}};
  return {{"model", "CAHVOR"},
          {"fx_px", k.fx_px},
          {"fy_px", k.fy_px},
          {"cx_px", k.cx_px},
          {"cy_px", k.cy_px},
          {"alpha_rad", k.alpha_rad},
          {"beta_rad", k.beta_rad},
          {"r", json::array({k.r0, k.r1, k.r2})},
          {"sigma_px",
           {{"fx", Number(c.intrinsics_sigma_px(0))},
            {"fy", Number(c.intrinsics_sigma_px(1))},
            {"cx", Number(c.intrinsics_sigma_px(2))},
            {"cy", Number(c.intrinsics_sigma_px(3))}}},
          {"rms_px", c.rms_px},
          {"observations", c.observations},
          {"tsai", t}};
}

// 1, 2, 5, 10, 20, 50, ... nearest below x.
double NiceBelow(double x) {
  if (!(x > 0)) return 1;
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * p <= x) return m * p;
  }
  return p;
}

}  // namespace

std::string CalibrationReportJson(const StereoCalibrationResult& r, const StereoObservations& obs,
                                  const std::vector<ViewNotes>& notes,
                                  const std::vector<std::string>& implausible) {
  json per_image = json::array();
  for (std::size_t i = 0; i < obs.views.size(); ++i) {
    const StereoView& v = obs.views[i];
    const ViewResult& vr = r.views[i];
    json e = {{"left", v.left_name},
              {"right", v.right_name},
              {"left_found", v.left_px.has_value()},
              {"right_found", v.right_px.has_value()},
              {"rms_left_px", vr.used_left ? json(vr.rms_left_px) : json(nullptr)},
              {"rms_right_px", vr.used_right ? json(vr.rms_right_px) : json(nullptr)}};
    if (i < notes.size()) {
      if (!notes[i].left_note.empty()) e["left_note"] = notes[i].left_note;
      if (!notes[i].right_note.empty()) e["right_note"] = notes[i].right_note;
    }
    per_image.push_back(e);
  }
  json outliers = json::array();
  for (const auto& res : r.residuals) {
    if (!res.outlier) continue;
    const StereoView& v = obs.views[static_cast<std::size_t>(res.view)];
    outliers.push_back(
        {{"image", res.camera == CameraSide::kLeft ? v.left_name : v.right_name},
         {"camera", res.camera == CameraSide::kLeft ? "left" : "right"},
         {"feature", res.feature},
         {"observed_px", json::array({res.observed_px.x(), res.observed_px.y()})},
         {"residual_px", json::array({Number(res.residual_px.x()), Number(res.residual_px.y())})}});
  }
  const Eigen::AngleAxisd aa(r.T_left_from_right.R);
  json R = json::array();
  for (int i = 0; i < 9; ++i)
    R.push_back(r.T_left_from_right.R(i / 3, i % 3));
  const auto& L = r.left_camera.intrinsics;
  const auto& Rt = r.right_camera.intrinsics;
  json j = {
      {"tool", "palace_calibrate"},
      {"board", ToString(obs.board)},
      {"image_size", json::array({obs.size.width_px, obs.size.height_px})},
      {"rms_px", r.rms_px},
      {"rms_left_px", r.left_camera.rms_px},
      {"rms_right_px", r.right_camera.rms_px},
      {"baseline_m", r.baseline_m},
      {"baseline_sigma_m", Number(r.baseline_sigma_m)},
      {"focal_length_px",
       {{"left", json::array({L.fx_px, L.fy_px})}, {"right", json::array({Rt.fx_px, Rt.fy_px})}}},
      {"principal_point_px",
       {{"left", json::array({L.cx_px, L.cy_px})}, {"right", json::array({Rt.cx_px, Rt.cy_px})}}},
      {"cameras", {{"left", CameraJson(r.left_camera)}, {"right", CameraJson(r.right_camera)}}},
      {"T_left_from_right",
       {{"R", R},
        {"t_m", Vector(r.T_left_from_right.t)},
        {"rotation_deg", aa.angle() * 180 / kPi}}},
      {"views_used",
       std::count_if(r.views.begin(), r.views.end(),
                     [](const ViewResult& v) { return v.used_left || v.used_right; })},
      {"per_image", per_image},
      {"outliers_dropped", r.outliers_dropped},
      {"outliers", outliers},
      {"solver", {{"iterations", r.solver_iterations}, {"report", r.solver_report}}},
  };
  j["plausible"] = implausible.empty();
  j["implausible"] = implausible;
  return j.dump(2) + "\n";
}

cv::Mat DrawResidualVectors(const StereoCalibrationResult& r, const StereoObservations& obs) {
  const int w = obs.size.width_px, h = obs.size.height_px;
  constexpr int kHeader = 28;
  cv::Mat canvas(h + kHeader, 2 * w + 10, CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<double> lengths;
  for (const auto& res : r.residuals) {
    if (!res.outlier) lengths.push_back(res.residual_px.norm());
  }
  double p95 = 0;
  if (!lengths.empty()) {
    std::sort(lengths.begin(), lengths.end());
    p95 = lengths[static_cast<std::size_t>(0.95 * static_cast<double>(lengths.size() - 1))];
  }
  // A 95th-percentile residual draws about 20 px long.
  const double scale = NiceBelow(p95 > 0 ? 20.0 / p95 : 1.0);
  for (int c = 0; c < 2; ++c) {
    const int x0 = c * (w + 10);
    cv::rectangle(canvas, cv::Rect(x0, kHeader, w, h), cv::Scalar(180, 180, 180));
    const CameraResult& cam = c == 0 ? r.left_camera : r.right_camera;
    char title[160];
    std::snprintf(title, sizeof(title), "%s: rms %.3f px, %d points, vectors x%g",
                  c == 0 ? "left" : "right", cam.rms_px, cam.observations, scale);
    cv::putText(canvas, title, cv::Point(x0 + 4, 19), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  for (const auto& res : r.residuals) {
    const int c = static_cast<int>(res.camera);
    const cv::Point2d origin(res.observed_px.x() + c * (w + 10), res.observed_px.y() + kHeader);
    if (res.outlier) {
      cv::drawMarker(canvas, origin, cv::Scalar(0, 0, 230), cv::MARKER_TILTED_CROSS, 9, 2);
      continue;
    }
    const cv::Point2d tip = origin + scale * cv::Point2d(res.residual_px.x(), res.residual_px.y());
    cv::line(canvas, origin, tip, cv::Scalar(200, 90, 0), 1, cv::LINE_AA);
    cv::circle(canvas, origin, 1, cv::Scalar(40, 40, 40), cv::FILLED);
  }
  return canvas;
}

}  // namespace palace::calib
