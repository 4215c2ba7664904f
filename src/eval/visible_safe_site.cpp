#include "palace/eval/visible_safe_site.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "palace/core/frames.hpp"
#include "palace/eval/visibility.hpp"
#include "truth_maps.hpp"

namespace palace::eval {

Expected<std::optional<VisibleSafeSite>> BestVisibleSafeSite(const sim::LandingTruth& truth,
                                                             const sim::ImageLandingTruth& image,
                                                             const sim::PosedRig& rig,
                                                             const sim::WorldRayCaster& caster,
                                                             int stride, double border_px) {
  if (stride < 1)
    return MakeError(ErrorCode::kInvalidArgument,
                     "truth stride: " + std::to_string(stride) + " (must be at least 1)");
  if (!(std::isfinite(border_px) && border_px >= 0))
    return MakeError(ErrorCode::kInvalidArgument, "image border: must be finite and >= 0 px");
  PALACE_RETURN_IF_ERROR(CheckTruthMaps(truth));
  const camera::ImageSize& size = rig.left.size();
  if (image.safe_u8.type() != CV_8UC1 || image.safe_u8.cols != size.width_px ||
      image.safe_u8.rows != size.height_px)
    return MakeError(ErrorCode::kInvalidArgument,
                     "image truth: not a CV_8UC1 map of the left camera's " +
                         std::to_string(size.width_px) + " x " + std::to_string(size.height_px) +
                         " pixels");

  const int n = truth.safe.rows;
  const double radius_m = 0.5 * truth.lander.base_m;
  std::vector<std::pair<float, int>> safe;  // (clearance, row-major cell), roomiest first
  for (int r = stride / 2; r < n; r += stride)
    for (int c = stride / 2; c < n; c += stride)
      if (truth.safe.at<unsigned char>(r, c))
        safe.emplace_back(truth.distance_to_hazard_m.at<float>(r, c), r * n + c);
  std::sort(safe.begin(), safe.end(), [](const auto& x, const auto& y) {
    return x.first > y.first || (x.first == y.first && x.second < y.second);
  });
  for (const auto& [clearance_m, cell] : safe) {
    const int r = cell / n, c = cell % n;
    const Eigen::Vector2d ne_m = truth.CellCenter(r, c);
    const double down_m = -static_cast<double>(truth.height_m.at<float>(r, c));
    const Eigen::Vector3d centre_ned_m(ne_m.x(), ne_m.y(), down_m);
    Eigen::Vector2d q_px;
    if (!rig.left.Project(centre_ned_m, &q_px) || !InsideImage(q_px, size, border_px)) continue;
    // The left camera's view of the centre is judged by its image's truth at that pixel (no
    // ray cast): a centre hidden behind an obstacle shows the obstacle there, which is unsafe.
    const int qx = static_cast<int>(std::lround(q_px.x()));
    const int qy = static_cast<int>(std::lround(q_px.y()));
    if (image.safe_u8.at<unsigned char>(qy, qx) != 255) continue;
    bool visible = SeesPoint(rig.right, caster, centre_ned_m, border_px);
    for (int k = 0; k < 8 && visible; ++k) {
      const double a = k * kPi / 4.0;
      const Eigen::Vector3d p_ned_m(ne_m.x() + radius_m * std::cos(a),
                                    ne_m.y() + radius_m * std::sin(a), down_m);
      visible = SeesPoint(rig.left, caster, p_ned_m, border_px) &&
                SeesPoint(rig.right, caster, p_ned_m, border_px);
    }
    if (visible)
      return std::optional<VisibleSafeSite>(
          VisibleSafeSite{r, c, centre_ned_m, static_cast<double>(clearance_m)});
  }
  return std::optional<VisibleSafeSite>();
}

}  // namespace palace::eval
