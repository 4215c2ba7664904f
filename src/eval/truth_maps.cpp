#include "truth_maps.hpp"

#include <string>

namespace palace::eval {

Status CheckTruthMaps(const sim::LandingTruth& truth) {
  const int n = truth.grid.cells();
  const auto is_grid = [n](const cv::Mat& m, int type) {
    return m.type() == type && m.rows == n && m.cols == n;
  };
  if (n < 1 || !is_grid(truth.safe, CV_8UC1) || !is_grid(truth.distance_to_hazard_m, CV_32FC1) ||
      !is_grid(truth.height_m, CV_32FC1))
    return MakeError(ErrorCode::kInvalidArgument, "landing truth: its maps are not its grid's " +
                                                      std::to_string(n) + " x " +
                                                      std::to_string(n) + " cells");
  return Status::Ok();
}

}  // namespace palace::eval
