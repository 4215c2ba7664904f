#include "trial_pictures.hpp"

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "cv_pfm.hpp"
#include "palace/camera/model_io.hpp"
#include "palace/slad/map_images.hpp"

namespace palace::campaign {

namespace fs = std::filesystem;

cv::Mat TruthOverlay(const cv::Mat& raw_left, const cv::Mat& truth_safe_u8,
                     const std::optional<Eigen::Vector2d>& site_in_raw) {
  cv::Mat out;
  cv::cvtColor(raw_left, out, cv::COLOR_GRAY2BGR);
  for (int y = 0; y < out.rows; ++y) {
    const unsigned char* truth = truth_safe_u8.ptr<unsigned char>(y);
    cv::Vec3b* p = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < out.cols; ++x) {
      if (truth[x] == 128) continue;
      // Half the grey, half the class colour (BGR): green safe, red unsafe.
      const int channel = truth[x] == 255 ? 1 : 2;
      for (int k = 0; k < 3; ++k)
        p[x][k] = static_cast<unsigned char>(p[x][k] / 2 + (k == channel ? 127 : 0));
    }
  }
  if (site_in_raw) {
    const cv::Point q(static_cast<int>(std::lround(site_in_raw->x())),
                      static_cast<int>(std::lround(site_in_raw->y())));
    const int radius = std::max(6, out.cols / 40);
    cv::circle(out, q, radius, cv::Scalar(0, 0, 0), 4, cv::LINE_AA);
    cv::circle(out, q, radius, cv::Scalar(0, 255, 255), 2, cv::LINE_AA);
  }
  return out;
}

Status WriteTrialPictures(const fs::path& dir, const TrialPictures& pictures,
                          const TrialRecord& record, double lander_base_m) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    return MakeError(ErrorCode::kIoError, dir.string() + ": cannot create (" + ec.message() + ")");
  const auto write = [&dir](const char* name, const cv::Mat& image) -> Status {
    const fs::path path = dir / name;
    if (image.empty() || !cv::imwrite(path.string(), image))
      return MakeError(ErrorCode::kIoError, path.string() + ": cannot write");
    return Status::Ok();
  };
  const slad::SladSite& site = *pictures.site;
  PALACE_RETURN_IF_ERROR(
      write("left_site.png", slad::MarkSiteOnImage(pictures.rectified_left, site)));
  const slad::Slad& s = *pictures.slad;
  if (!s.elevation().elevation_m.empty() && !s.maps().cost.empty()) {
    const slad::SladMapImages maps =
        slad::RenderMapImages(s.elevation(), s.maps(), site, lander_base_m, 1);
    PALACE_RETURN_IF_ERROR(write("slad_maps.png", maps.mosaic));
  }
  PALACE_RETURN_IF_ERROR(write(
      "truth.png", TruthOverlay(pictures.raw_left, pictures.truth_safe_u8, pictures.site_in_raw)));
  PALACE_RETURN_IF_ERROR(tools::WritePfmImage((dir / "range.pfm").string(), pictures.range_m));
  PALACE_RETURN_IF_ERROR(
      camera::WriteCameraModel(pictures.rectified_left_model, (dir / "left_rect.cahvor").string()));
  PALACE_RETURN_IF_ERROR(write("left.png", pictures.raw_left));
  PALACE_RETURN_IF_ERROR(write("right.png", pictures.raw_right));
  for (const auto& [model, name] : {std::pair{&pictures.left_model, "left.cahvor"},
                                    std::pair{&pictures.right_model, "right.cahvor"}})
    PALACE_RETURN_IF_ERROR(camera::WriteCameraModel(*model, (dir / name).string()));
  const fs::path json_path = dir / "trial.json";
  std::ofstream file(json_path);
  file << ToJson(record).dump(2) << "\n";
  if (!file) return MakeError(ErrorCode::kIoError, json_path.string() + ": cannot write");
  return Status::Ok();
}

}  // namespace palace::campaign
